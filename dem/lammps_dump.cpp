#include "dem/lammps_dump.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "dem/config.hpp"
#include "dem/lammps_deck.hpp"

namespace cvd::dem {

std::size_t DumpTable::col(const std::string& name) const {
  for (std::size_t k = 0; k < columns.size(); ++k)
    if (columns[k] == name) return k;
  throw std::runtime_error("LAMMPS dump has no column " + name);
}

DumpTable read_lammps_dump(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot read " + path);
  DumpTable t;
  std::string line;
  long count = 0;
  while (std::getline(f, line)) {
    if (line.rfind("ITEM: TIMESTEP", 0) == 0) {
      std::getline(f, line);
      t.timestep = std::stoll(line);
    } else if (line.rfind("ITEM: NUMBER OF", 0) == 0) {
      std::getline(f, line);
      count = std::stol(line);
    } else if (line.rfind("ITEM: ATOMS", 0) == 0 || line.rfind("ITEM: ENTRIES", 0) == 0) {
      std::istringstream h(line.substr(line.find(':') + 1));
      std::string w;
      h >> w;  // ATOMS / ENTRIES
      t.columns.clear();
      while (h >> w) t.columns.push_back(w);
      t.rows.assign(static_cast<std::size_t>(count), {});
      for (long r = 0; r < count && std::getline(f, line); ++r) {
        std::istringstream in(line);
        auto& row = t.rows[static_cast<std::size_t>(r)];
        row.resize(t.columns.size());
        for (auto& v : row) {
          std::string tok;
          in >> tok;
          v = std::stod(tok);
        }
      }
    }
  }
  return t;
}

Snapshot read_lammps_stage(const std::string& dir, const std::string& stage) {
  const auto atoms = read_lammps_dump(dir + "/" + lammps_dump_name(stage, "atoms"));
  Snapshot s;
  s.step = atoms.timestep;
  const std::size_t n = atoms.rows.size();
  auto vec = [&](const DumpTable& t, const std::vector<double>& row, const char* a,
                 const char* b, const char* c) {
    return Vec3{row[t.col(a)], row[t.col(b)], row[t.col(c)]};
  };
  s.position.resize(n);
  s.velocity.resize(n);
  s.omega.resize(n);
  s.force.resize(n);
  s.torque.resize(n);
  s.radius.resize(n);
  s.mass.resize(n);
  for (const auto& row : atoms.rows) {
    const auto i = static_cast<std::size_t>(row[atoms.col("id")]) - 1;
    s.position[i] = vec(atoms, row, "x", "y", "z");
    s.velocity[i] = vec(atoms, row, "vx", "vy", "vz");
    s.omega[i] = vec(atoms, row, "omegax", "omegay", "omegaz");
    s.force[i] = vec(atoms, row, "fx", "fy", "fz");
    s.torque[i] = vec(atoms, row, "tqx", "tqy", "tqz");
    s.radius[i] = row[atoms.col("radius")];
    s.mass[i] = row[atoms.col("mass")];
  }
  const auto pairs = read_lammps_dump(dir + "/" + lammps_dump_name(stage, "pairs"));
  for (const auto& row : pairs.rows) {
    PairContact c;
    c.i = static_cast<std::int32_t>(row[0]) - 1;
    c.j = static_cast<std::int32_t>(row[1]) - 1;
    c.force = {row[2] + row[5], row[3] + row[6], row[4] + row[7]};
    const auto &xi = s.position[c.i], &xj = s.position[c.j];
    c.branch = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
    c.point = {0.5 * (xi[0] + xj[0]), 0.5 * (xi[1] + xj[1]), 0.5 * (xi[2] + xj[2])};
    s.contacts.push_back(c);
  }
  const auto walls = read_lammps_dump(dir + "/" + lammps_dump_name(stage, "walls"));
  for (const auto& row : walls.rows) {
    const auto i = static_cast<std::int32_t>(row[walls.col("id")]) - 1;
    for (int w = 0; w < wall_count; ++w) {
      const std::size_t c0 = 1 + 8 * static_cast<std::size_t>(w);
      if (row[c0] == 0.0) continue;  // column 1 is the atom's tag while in contact
      WallContact c;
      c.i = i;
      c.wall = w;
      c.force = {row[c0 + 1], row[c0 + 2], row[c0 + 3]};
      c.point = {row[c0 + 4], row[c0 + 5], row[c0 + 6]};
      const auto& x = s.position[i];
      c.branch = {x[0] - c.point[0], x[1] - c.point[1], x[2] - c.point[2]};
      s.wall_contacts.push_back(c);
    }
  }
  return s;
}

}  // namespace cvd::dem
