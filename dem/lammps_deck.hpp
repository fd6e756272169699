#pragma once
// A LAMMPS input deck of a scene (`cvd lammps`): the same particles at the
// same positions (written with 17 significant digits, so they read back to
// the same doubles), the same contact and wall laws (pair gran/hooke/history,
// one fix wall/gran hooke/history per wall with its own law), gravity, the
// nve/sphere integrator and the settle / perturb / relax protocol, with
// dumps of atoms, pair contacts and wall contacts. Each atom carries its own
// diameter (data file) and, with spread sizes, its own mass (atomfile). Runs with Debian's `lmp`
// (29 Sep 2021), serial or under mpirun.
#include <cstdint>
#include <string>
#include <vector>

#include "dem/config.hpp"
#include "dem/particles.hpp"

namespace cvd::dem {

struct LammpsDeckOptions {
  // protocol: settle, dump "initial", load, relax, dump "final".
  // steps: run this many steps from the given state, dump "final".
  enum class Kind { protocol, steps } kind = Kind::protocol;
  std::int64_t steps = 0;
  std::vector<long> loaded;  // particle indices carrying the load (protocol)
  bool thermo = true;        // progress lines in the LAMMPS log
};

// File names inside the deck directory.
inline constexpr const char* lammps_input_name = "in.cvd";
inline constexpr const char* lammps_data_name = "data.cvd";
// Spread sizes (particle.size.spread > 0): the per-atom masses, a LAMMPS
// atomfile (`variable ... atomfile`, then `set group all mass v_...`).
inline constexpr const char* lammps_mass_name = "masses.cvd";
// Dumps the deck writes, for stage "initial" or "final":
//   <stage>_atoms.dump  id x y z vx vy vz omegax.. fx fy fz tqx tqy tqz radius mass
//   <stage>_pairs.dump  (local) i j fn_x fn_y fn_z ft_x ft_y ft_z (ids; normal and
//                       tangential force on i from j)
//   <stage>_walls.dump  id f_<wall>[1..8] per wall (tag, force, point, radius)
std::string lammps_dump_name(const std::string& stage, const std::string& what);
// The id of wall w's fix wall/gran (f_<id>[k] in the walls dump).
const char* wall_fix_id(int w);

std::string lammps_data_file(const DemConfig& c, const Particles& p);
// The atomfile of the particles' masses (id, mass with 17 digits).
std::string lammps_mass_file(const Particles& p);
std::string lammps_input(const DemConfig& c, const LammpsDeckOptions& o);

// Writes in.cvd and data.cvd (and masses.cvd with spread sizes) into dir
// (created), each through a temporary name and a rename.
void write_lammps_deck(const std::string& dir, const DemConfig& c, const Particles& p,
                       const LammpsDeckOptions& o);

}  // namespace cvd::dem
