#pragma once
// Typed settings of the discrete-element stage. Filled by app/scene_parser,
// consumed by dem/; no text parsing here. Units: d, m, g (docs/model.md §1).
#include <array>
#include <cstdint>
#include <string>

namespace cvd::dem {

// One linear spring-dashpot contact law with a Coulomb cap (docs/model.md §3).
struct ContactParameters {
  double kn = 1e5;       // normal stiffness [mg/d]
  double kt = 1e5;       // tangential stiffness [mg/d]
  double gamma_n = 50;   // normal damping [sqrt(g/d)]
  double gamma_t = 25;   // tangential damping [sqrt(g/d)]
  double mu = 1.0;       // Coulomb friction coefficient
};

// The five walls of the open-top box, in this order everywhere.
enum class Wall : int { base = 0, xlo = 1, xhi = 2, ylo = 3, yhi = 4 };
inline constexpr int wall_count = 5;
inline constexpr std::array<const char*, wall_count> wall_names = {"base", "xlo", "xhi",
                                                                    "ylo", "yhi"};

// Size polydispersity (dem/size_dispersity.hpp; the scene keys are in
// [box], beside the vacancies): the relative spread of the diameters, the
// distribution they are drawn from and the seed of the draw.
enum class SizeDistribution { uniform, gaussian };
struct SizeDispersity {
  double spread = 0;  // standard deviation of the diameters over their mean; 0 = equal spheres
  SizeDistribution distribution = SizeDistribution::uniform;
  std::uint64_t seed = 1;
};

struct ParticleParameters {
  double diameter = 1.0;  // [d]; the mean diameter when the sizes are spread
  double mass = 1.0;      // [m]; the mass of a sphere of diameter d
  SizeDispersity size;
};

// FCC array in the box (docs/model.md §2): sides in cubic lattice constants.
struct BoxParameters {
  int nx = 7;       // lattice constants along x
  int ny = 7;       // lattice constants along y
  int layers = 14;  // (001) particle layers
  // Lattice sites left empty (dem/vacancies.hpp): the fraction of all sites
  // and the seed of their draw.
  double vacancy_fraction = 0;
  std::uint64_t vacancy_seed = 1;
};

// The perturbation (docs/model.md §5).
struct LoadParameters {
  double force = 1.0;  // total downward force F_app [mg]
  int particles = 2;   // top-layer particles nearest the axis sharing it
  // Time steps over which the load rises linearly from 0 to F_app after the
  // settle (then stays); 0 = all at once, docs/model.md §5. Dynamics only.
  std::int64_t ramp_steps = 0;
};

enum class Route { dynamics, minimiser, linear, automatic };

// Time integration and the settle/relax protocol.
struct ProtocolParameters {
  double dt = 0;                       // time step [sqrt(d/g)]; resolved, never 0 after parsing
  double steps_per_collision = 50;     // dt = t_c / this when dt is not given
  double gravity = 1.0;                // [g], along -z
  double settle_ke_tol = 1e-16;        // kinetic energy per particle [mgd]
  double relax_ke_tol = 1e-16;         // same, after the perturbation
  double force_tol = 1e-6;             // largest net force on a particle [mg]
  std::int64_t max_steps = 20'000'000; // per stage; exceeding it is a failure
  int check_every = 1000;              // steps between convergence checks
  std::int64_t checkpoint_every = 0;   // steps between checkpoints, 0 = off
  double skin = 0.1;                   // Verlet-list skin [d]
  int threads = 0;                     // OpenMP threads, 0 = all cores
  Route route = Route::dynamics;
};

struct DemConfig {
  ParticleParameters particle;
  ContactParameters contact;                       // particle-particle
  std::array<ContactParameters, wall_count> wall;  // per wall, same law
  BoxParameters box;
  LoadParameters load;
  ProtocolParameters protocol;
};

}  // namespace cvd::dem
