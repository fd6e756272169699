#include "dem/lammps_deck.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "common/atomic_file.hpp"
#include "dem/derived.hpp"
#include "dem/packing.hpp"

namespace cvd::dem {

namespace {

std::string g17(double v) { return fmt::format("{:.17g}", v); }

std::string law_args(const ContactParameters& l) {
  // dampflag 1: tangential damping on (gamma_t as given).
  return fmt::format("{} {} {} {} {} 1", g17(l.kn), g17(l.kt), g17(l.gamma_n), g17(l.gamma_t),
                     g17(l.mu));
}

std::string wall_geometry(const WallPlane& w) {
  static const char* style[3] = {"xplane", "yplane", "zplane"};
  // A lower wall (particles above it) is "lo NULL", an upper one "NULL hi".
  return w.sign > 0 ? fmt::format("{} {} NULL", style[w.axis], g17(w.position))
                    : fmt::format("{} NULL {}", style[w.axis], g17(w.position));
}

}  // namespace

const char* wall_fix_id(int w) {
  static const char* ids[wall_count] = {"wall_base", "wall_xlo", "wall_xhi", "wall_ylo",
                                        "wall_yhi"};
  return ids[w];
}

std::string lammps_dump_name(const std::string& stage, const std::string& what) {
  return stage + "_" + what + ".dump";
}

std::string lammps_data_file(const DemConfig& c, const Particles& p) {
  const auto walls = box_walls(c);
  const double hx = walls[static_cast<int>(Wall::xhi)].position;
  const double hy = walls[static_cast<int>(Wall::yhi)].position;
  double ztop = 0;
  for (double z : p.z) ztop = std::max(ztop, z);
  const double d = c.particle.diameter;
  std::string s = "LAMMPS data file written by cvd lammps (atom_style sphere)\n\n";
  s += fmt::format("{} atoms\n1 atom types\n\n", p.size());
  // Open space around the box: LAMMPS drops atoms that leave a fixed boundary.
  s += fmt::format("{} {} xlo xhi\n", g17(-hx - d), g17(hx + d));
  s += fmt::format("{} {} ylo yhi\n", g17(-hy - d), g17(hy + d));
  s += fmt::format("{} {} zlo zhi\n\n", g17(-d), g17(2 * ztop + 10 * d));
  // atom-ID atom-type diameter density x y z; the mass is set exactly in the
  // input with `set ... mass` (per atom from masses.cvd with spread sizes),
  // so the density here only has to be positive.
  s += "Atoms # sphere\n\n";
  for (std::size_t i = 0; i < p.size(); ++i)
    s += fmt::format("{} 1 {} 1 {} {} {}\n", i + 1, g17(2 * p.radius[i]), g17(p.x[i]),
                     g17(p.y[i]), g17(p.z[i]));
  s += "\nVelocities\n\n";
  for (std::size_t i = 0; i < p.size(); ++i)
    s += fmt::format("{} {} {} {} {} {} {}\n", i + 1, g17(p.vx[i]), g17(p.vy[i]), g17(p.vz[i]),
                     g17(p.wx[i]), g17(p.wy[i]), g17(p.wz[i]));
  return s;
}

std::string lammps_mass_file(const Particles& p) {
  std::string s = "# per-atom masses written by cvd lammps (variable atomfile)\n";
  s += fmt::format("{}\n", p.size());
  for (std::size_t i = 0; i < p.size(); ++i) s += fmt::format("{} {}\n", i + 1, g17(p.mass[i]));
  return s;
}

// Long: the LAMMPS input script itself, one line a command in the order LAMMPS reads them, so the deck can be read against the code top to bottom.
std::string lammps_input(const DemConfig& c, const LammpsDeckOptions& o) {
  const auto& pr = c.protocol;
  const auto walls = box_walls(c);
  std::string s;
  auto line = [&s](const std::string& l) { s += l + "\n"; };
  line("# LAMMPS deck written by `cvd lammps` (reference: LAMMPS 29 Sep 2021).");
  line("# Units: lj with d = m = g = 1 as in cvd (docs/model.md section 1).");
  line("units lj");
  line("atom_style sphere");
  line("atom_modify map array");
  line("dimension 3");
  line("boundary f f f");
  // Split the domain in x and y only: the open space above the packing would
  // otherwise give the upper ranks of a z split no atoms (measured with
  // `mpirun -np 2`: one rank held all 5488 atoms of the 14 x 14 x 14 box and
  // the run was no faster than serial).
  line("processors * * 1");
  line("comm_modify vel yes");
  line(fmt::format("read_data {}", lammps_data_name));
  line(fmt::format("set type 1 mass {}", g17(c.particle.mass)));
  if (c.particle.size.spread > 0) {
    // Spread sizes: each atom's mass m (d_i/d)^3 as cvd computed it.
    line(fmt::format("variable atom_mass atomfile {}", lammps_mass_name));
    line("set group all mass v_atom_mass");
  }
  line("");
  line(fmt::format("pair_style gran/hooke/history {}", law_args(c.contact)));
  line("pair_coeff * *");
  line(fmt::format("neighbor {} bin", g17(pr.skin)));
  line("neigh_modify delay 0 every 1 check yes");
  line(fmt::format("timestep {}", g17(pr.dt)));
  line("");
  line("fix integrate all nve/sphere");
  line("# Walls first, then gravity, then the load: the order cvd adds forces in.");
  for (int w = 0; w < wall_count; ++w)
    line(fmt::format("fix {} all wall/gran hooke/history {} {} contacts", wall_fix_id(w),
                     law_args(c.wall[w]), wall_geometry(walls[w])));
  line(fmt::format("fix gravity all gravity {} vector 0 0 -1", g17(pr.gravity)));
  line("");
  line("compute ke_t all ke");
  line("compute ke_r all erotate/sphere");
  line("variable ke_per_particle equal (c_ke_t+c_ke_r)/atoms");
  line("variable fmag atom sqrt(fx*fx+fy*fy+fz*fz)");
  line("compute fmax all reduce max v_fmag");
  // pair/local fx fy fz is the normal part only (single() returns ccel);
  // p1 p2 p3 are the tangential force components.
  line("compute pair_force all pair/local fx fy fz p1 p2 p3");
  line("compute pair_ids all property/local patom1 patom2");
  line(fmt::format("thermo {}", std::max(1, pr.check_every)));
  line("thermo_style custom step v_ke_per_particle c_fmax");
  line("thermo_modify norm no flush yes");
  line("");

  std::string walls_cols;
  for (int w = 0; w < wall_count; ++w)
    for (int k = 1; k <= 8; ++k) walls_cols += fmt::format(" f_{}[{}]", wall_fix_id(w), k);
  // The dumps of a stage come from a zero-step run: LAMMPS refreshes its
  // computes (pair/local needs a current neighbour list) at the setup of a
  // run, recomputing the forces without advancing any history.
  auto dumps = [&](const std::string& stage) {
    line(fmt::format(
        "dump atoms all custom 1 {} id x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz "
        "radius mass",
        lammps_dump_name(stage, "atoms")));
    line("dump_modify atoms format float %.17g sort id");
    line(fmt::format("dump pairs all local 1 {} c_pair_ids[1] c_pair_ids[2] c_pair_force[1] "
                     "c_pair_force[2] c_pair_force[3] c_pair_force[4] c_pair_force[5] "
                     "c_pair_force[6]",
                     lammps_dump_name(stage, "pairs")));
    line("dump_modify pairs format float %.17g");
    line(fmt::format("dump walls all custom 1 {} id{}", lammps_dump_name(stage, "walls"),
                     walls_cols));
    line("dump_modify walls format float %.17g sort id");
    line("run 0");
    line("undump atoms");
    line("undump pairs");
    line("undump walls");
  };

  if (o.kind == LammpsDeckOptions::Kind::steps) {
    line(fmt::format("run {}", o.steps));
    dumps("final");
    return s;
  }

  // Settle and relax end at the first check (every check_every steps of the
  // global step count) with the kinetic energy per particle and the largest
  // net force both below their tolerances, as in cvd.
  line("# Settle");
  line(fmt::format("variable settled equal (v_ke_per_particle<{})*(c_fmax<{})",
                   g17(pr.settle_ke_tol), g17(pr.force_tol)));
  line(fmt::format("fix halt_settle all halt {} v_settled > 0.5 error continue",
                   std::max(1, pr.check_every)));
  line(fmt::format("run {}", pr.max_steps));
  line("unfix halt_settle");
  dumps("initial");
  line("");
  line("# Perturb: the load on the top particle(s) nearest the axis");
  std::string ids;
  for (long i : o.loaded) ids += fmt::format(" {}", i + 1);
  line(fmt::format("group loaded id{}", ids));
  const double per = o.loaded.empty() ? 0.0 : c.load.force / static_cast<double>(o.loaded.size());
  if (c.load.ramp_steps > 0) {
    // load.ramp_steps: the load rises over one run (ramp() goes from 0 to
    // the full load across it, step by step), then stays for the relax.
    line(fmt::format("variable ramped_load equal ramp(0.0,{})", g17(-per)));
    line("fix load loaded addforce 0.0 0.0 v_ramped_load");
    line(fmt::format("run {}", c.load.ramp_steps));
    line("unfix load");
  }
  line(fmt::format("fix load loaded addforce 0.0 0.0 {}", g17(-per)));
  line(fmt::format("variable relaxed equal (v_ke_per_particle<{})*(c_fmax<{})",
                   g17(pr.relax_ke_tol), g17(pr.force_tol)));
  line(fmt::format("fix halt_relax all halt {} v_relaxed > 0.5 error continue",
                   std::max(1, pr.check_every)));
  line(fmt::format("run {}", pr.max_steps - c.load.ramp_steps));  // the ramp counts towards max_steps
  dumps("final");
  return s;
}

void write_lammps_deck(const std::string& dir, const DemConfig& c, const Particles& p,
                       const LammpsDeckOptions& o) {
  const std::filesystem::path deck(dir);
  std::filesystem::create_directories(deck);
  write_text_atomically((deck / lammps_data_name).string(), lammps_data_file(c, p));
  if (c.particle.size.spread > 0) write_text_atomically((deck / lammps_mass_name).string(), lammps_mass_file(p));
  write_text_atomically((deck / lammps_input_name).string(), lammps_input(c, o));
}

}  // namespace cvd::dem
