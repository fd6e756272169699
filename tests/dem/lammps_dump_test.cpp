// The LAMMPS dump reader on well-formed and hostile dumps: columns found by
// name, and every empty, truncated, binary or inconsistent file refused with
// a DumpError naming the file and the line (and `cvd cg` exiting 2 on it).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "dem/lammps_dump.hpp"
#include "lammps_support.hpp"
#include "tests/support/test_support.hpp"

namespace cvd::dem {
namespace {

namespace fs = std::filesystem;

const char* atoms_header = "id x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz radius mass";

std::string atom_row(int id, double x, double y, double z) {
  return std::to_string(id) + " " + std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(z) +
         " 0 0 0 0 0 0 0 0 -1 0 0 0 0.5 1\n";
}

std::string table(const std::string& kind, long count, const std::string& header, const std::string& rows) {
  return "ITEM: TIMESTEP\n100\nITEM: NUMBER OF " + kind + "\n" + std::to_string(count) +
         "\nITEM: BOX BOUNDS ff ff ff\n-2 2\n-2 2\n0 4\nITEM: " + kind + " " + header + "\n" + rows;
}

std::string walls_header() {
  std::string h = "id";
  for (int w = 0; w < wall_count; ++w)
    for (int k = 1; k <= 8; ++k) h += " f_" + std::string(wall_fix_id(w)) + "[" + std::to_string(k) + "]";
  return h;
}

// Three atoms in a row on the base; 1-2 and 2-3 touch; atom 1 touches the base.
struct Stage {
  std::string atoms = table("ATOMS", 3, atoms_header,
                            atom_row(1, 0, 0, 0.5) + atom_row(2, 1, 0, 0.5) + atom_row(3, 2, 0, 0.5));
  std::string pairs = table("ENTRIES", 2,
                            "c_pair_ids[1] c_pair_ids[2] c_pair_force[1] c_pair_force[2] c_pair_force[3] "
                            "c_pair_force[4] c_pair_force[5] c_pair_force[6]",
                            "1 2 -0.5 0 0 0 0 0.1\n2 3 -0.25 0 0 0 0 0.2\n");
  std::string walls = [] {
    std::string rows;
    for (int id = 1; id <= 3; ++id) {
      rows += std::to_string(id);
      for (int w = 0; w < wall_count; ++w)
        rows += (w == 0 && id == 1) ? " 1 0 0 1.5 0 0 0 0.5" : " 0 0 0 0 0 0 0 0";
      rows += "\n";
    }
    return table("ATOMS", 3, walls_header(), rows);
  }();
};

std::string write_stage(const std::string& name, const Stage& s) {
  const auto dir = testing::fresh_dir("dump_" + name);
  std::ofstream(dir + "/final_atoms.dump") << s.atoms;
  std::ofstream(dir + "/final_pairs.dump") << s.pairs;
  std::ofstream(dir + "/final_walls.dump") << s.walls;
  return dir;
}

// read_lammps_stage refuses the stage with a message naming `file` and `where`.
void expect_refused(const std::string& name, const Stage& s, const std::string& file, const std::string& where,
                    const std::string& text) {
  const auto dir = write_stage(name, s);
  try {
    read_lammps_stage(dir, "final");
    ADD_FAILURE() << name << ": accepted";
  } catch (const DumpError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(dir + "/" + file + where), std::string::npos) << name << ": " << msg;
    EXPECT_NE(msg.find(text), std::string::npos) << name << ": " << msg << "\nwanted: " << text;
  }
  fs::remove_all(dir);
}

TEST(LammpsDump, ReadsAWellFormedStage) {
  const auto dir = write_stage("good", Stage{});
  const Snapshot s = read_lammps_stage(dir, "final");
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s.step, 100);
  EXPECT_DOUBLE_EQ(s.position[2][0], 2.0);
  ASSERT_EQ(s.contacts.size(), 2u);
  EXPECT_EQ(s.contacts[1].i, 1);
  EXPECT_EQ(s.contacts[1].j, 2);
  EXPECT_DOUBLE_EQ(s.contacts[1].force[0], -0.25);  // normal + tangential parts summed
  EXPECT_DOUBLE_EQ(s.contacts[1].force[2], 0.2);
  ASSERT_EQ(s.wall_contacts.size(), 1u);
  EXPECT_EQ(s.wall_contacts[0].i, 0);
  EXPECT_DOUBLE_EQ(s.wall_contacts[0].force[2], 1.5);
  fs::remove_all(dir);
}

TEST(LammpsDump, ReadsColumnsByTheirNamesInAnyOrder) {
  // id last, mass and radius first, no velocities: the same positions, zero velocities.
  Stage s;
  s.atoms = table("ATOMS", 3, "mass radius type x y z id",
                  "1 0.5 1 2 0 0.5 3\n1 0.5 1 0 0 0.5 1\n1 0.5 1 1 0 0.5 2\n");
  const auto dir = write_stage("reordered", s);
  const Snapshot r = read_lammps_stage(dir, "final");
  ASSERT_EQ(r.size(), 3u);
  EXPECT_DOUBLE_EQ(r.position[0][0], 0.0);
  EXPECT_DOUBLE_EQ(r.position[1][0], 1.0);
  EXPECT_DOUBLE_EQ(r.position[2][0], 2.0);
  EXPECT_DOUBLE_EQ(r.velocity[2][0], 0.0);
  EXPECT_DOUBLE_EQ(r.radius[1], 0.5);
  fs::remove_all(dir);
}

TEST(LammpsDump, RefusesFewerRowsThanTheHeaderAnnounces) {
  Stage s;
  s.atoms = table("ATOMS", 5, atoms_header, atom_row(1, 0, 0, 0.5) + atom_row(2, 1, 0, 0.5));
  expect_refused("truncated", s, "final_atoms.dump", ":11:", "announces 5 rows, the file ends after 2");
}

TEST(LammpsDump, RefusesAnEmptyDump) {
  Stage s;
  s.atoms = "";
  expect_refused("empty", s, "final_atoms.dump", ":", "empty file");
}

TEST(LammpsDump, RefusesABinaryDump) {
  Stage s;
  s.atoms = std::string("\x64\0\0\0\0\0\0\0\x03\0\0\0\0\0\0\0\x01", 17) + "\n";
  expect_refused("binary", s, "final_atoms.dump", ":1:", "binary");
}

TEST(LammpsDump, RefusesARowCutShort) {
  Stage s;
  s.atoms = table("ATOMS", 2, atoms_header, atom_row(1, 0, 0, 0.5) + "2 1 0 0.5\n");
  expect_refused("short_row", s, "final_atoms.dump", ":11:", "4 values where the header names 18 columns");
}

TEST(LammpsDump, RefusesInfAndNanCoordinates) {
  Stage s;
  s.atoms = table("ATOMS", 3, atoms_header,
                  atom_row(1, 0, 0, 0.5) + "2 inf 0 0.5 0 0 0 0 0 0 0 0 -1 0 0 0 0.5 1\n" + atom_row(3, 2, 0, 0.5));
  expect_refused("inf", s, "final_atoms.dump", ":11:", "column 'x': 'inf' is not a finite number");
  s.atoms = table("ATOMS", 3, atoms_header,
                  atom_row(1, 0, 0, 0.5) + atom_row(2, 1, 0, 0.5) + "3 2 nan 0.5 0 0 0 0 0 0 0 0 -1 0 0 0 0.5 1\n");
  expect_refused("nan", s, "final_atoms.dump", ":12:", "column 'y': 'nan' is not a finite number");
}

TEST(LammpsDump, RefusesAtomIdsOutOfRangeOrTwice) {
  Stage s;
  s.atoms = table("ATOMS", 3, atoms_header, atom_row(1, 0, 0, 0.5) + atom_row(-3, 1, 0, 0.5) + atom_row(3, 2, 0, 0.5));
  expect_refused("id_negative", s, "final_atoms.dump", ":11:", "id -3 is not an atom id");
  s.atoms = table("ATOMS", 3, atoms_header, atom_row(1, 0, 0, 0.5) + atom_row(2, 1, 0, 0.5) + atom_row(7, 2, 0, 0.5));
  expect_refused("id_high", s, "final_atoms.dump", ":12:", "id 7 is not an atom id");
  s.atoms = table("ATOMS", 3, atoms_header, atom_row(1, 0, 0, 0.5) + atom_row(2, 1, 0, 0.5) + atom_row(2, 2, 0, 0.5));
  expect_refused("id_twice", s, "final_atoms.dump", ":12:", "atom id 2 appears twice (first on line 11)");
}

TEST(LammpsDump, RefusesPairAndWallIdsOutOfRange) {
  Stage s;
  s.pairs = table("ENTRIES", 1,
                  "c_pair_ids[1] c_pair_ids[2] c_pair_force[1] c_pair_force[2] c_pair_force[3] "
                  "c_pair_force[4] c_pair_force[5] c_pair_force[6]",
                  "1 40 -0.5 0 0 0 0 0.1\n");
  expect_refused("pair_id", s, "final_pairs.dump", ":10:", "pair id 40 is not an atom id");
  Stage w;
  w.walls.replace(w.walls.rfind("\n3 "), 3, "\n9 ");
  expect_refused("wall_id", w, "final_walls.dump", ":12:", "id 9 is not an atom id");
}

TEST(LammpsDump, RefusesADumpWithoutANeededColumn) {
  Stage s;
  s.atoms = table("ATOMS", 1, "id x y z mass", "1 0 0 0.5 1\n");
  expect_refused("no_radius", s, "final_atoms.dump", ":9:", "no column 'radius'");
}

TEST(LammpsDump, CgExitsTwoNamingTheDumpAndLine) {
  const auto dir = testing::fresh_dir("dump_cli");
  Stage s;
  s.atoms = table("ATOMS", 5, atoms_header, atom_row(1, 0, 0, 0.5));
  for (const char* stage : {"initial", "final"}) {
    std::ofstream(dir + "/" + stage + "_atoms.dump") << s.atoms;
    std::ofstream(dir + "/" + stage + "_pairs.dump") << s.pairs;
    std::ofstream(dir + "/" + stage + "_walls.dump") << s.walls;
  }
  std::ofstream(dir + "/scene.toml") << "[box]\nn = 2\nlayers = 2\n[load]\nparticles = 1\n";
  const auto r = testing_support::run_command(std::string(CVD_BINARY) + " cg " + dir + " --scene " + dir +
                                              "/scene.toml");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(dir + "/initial_atoms.dump:10:"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(fs::path(dir) / "cg"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cvd::dem
