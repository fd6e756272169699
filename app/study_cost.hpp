#pragma once
// The cost model behind `cvd study --dry-run`: an estimate of the seconds one
// run of a study takes, per stage, from the scene's sizes and route. It is a
// model, not a measurement: its constants are measured figures (cited at each)
// and its step counts are typical ones, so a run can take several times more
// or less (a frictional settle, a static route that falls back to dynamics).
#include <algorithm>
#include <cmath>

#include "app/fem_box_scene.hpp"
#include "app/scene.hpp"
#include "dem/derived.hpp"
#include "fem/formulation.hpp"
#include "fem/mesh_count.hpp"

namespace cvd::app {

// Damped-dynamics throughput on this CPU (AVX2 + FMA, no AVX-512, 2 threads):
// bench/dem/RESULTS.md measures 5488 particles x 20000 steps in 3.6-4.7 s
// (about 2.7e7 particle-steps/s) on an AVX-512 CPU and the portable kernel at
// about half of that ("Instruction sets").
inline constexpr double dem_particle_steps_per_second = 1.3e7;
// Steps of a damped-dynamics settle and of the relaxation after the load:
// typical lengths, not bounds (bench/static/RESULTS.md "The load path": 50000
// to 68000 steps after the settle for the sudden load; the settle of a
// 137200-particle 14-layer box takes about an hour, some 3e5 steps at the
// throughput above). Both stages end earlier when they converge and fail at
// dem.max_steps, so each is capped there.
inline constexpr double dem_settle_steps = 3.0e5;
inline constexpr double dem_response_steps = 6.0e4;
// The static routes (linear, minimiser, auto): the 100 d box end to end on
// the auto route, 137200 particles in 51.9 s wall on an AVX-512 CPU, settle
// and response (bench/static/RESULTS.md "The 100 d box end to end"), doubled
// for this CPU's kernel: seconds per particle.
inline constexpr double dem_static_seconds_per_particle = 2 * 51.9 / 137200;
// ... of which the response alone (9.8 s of the 51.9 s), for a run that
// starts from a settled state another run kept (a force sweep settles once).
inline constexpr double dem_static_response_seconds_per_particle = 2 * 9.8 / 137200;
// Coarse-graining: time grows as grid points x contacts within the kernel's
// reach, which is about constant per point at the default width
// (bench/cg/RESULTS.md: the 988036-point base map of the 137200-particle box,
// both snapshots, 27.7-30.8 CPU-s on the portable kernel, this CPU's route):
// seconds per grid point on 2 threads.
inline constexpr double cg_seconds_per_point = 29.0 / 988036 / 2;
// FEM: the 100 d box's default mesh (element_size 8, load_element_size 0.5),
// Q2, 301401 unknowns in 15-16 s on 2 ranks (bench/fem/RESULTS.md): seconds
// per unknown, applied to the unknowns of the scene's own mesh (the one
// fem.accuracy chose, or the sizes given), counted from the grading rule.
inline constexpr double fem_seconds_per_dof = 15.5 / 301401;
// Per run: the stage processes' start, reading and writing the run
// directory and the comparison. Measured on this CPU (shared), a 2-run study
// of a 72-particle box without FEM: cg 1.1-1.6 s and compare 2.0-2.2 s wall
// per run, nearly all of it start-up and files.
inline constexpr double run_fixed_seconds = 3.0;
// The comparison itself grows with the CG grid it reads and smooths the
// continua onto: in the reference study (docs/results.md) its stage took
// 24 s on the 100 d box (about 1.13e6 points of base map and slice) and
// 4-7 s on the 40 d one (2.0e5): seconds per grid point, beside the start-up
// part above.
inline constexpr double compare_seconds_per_point = 21.0 / 1.13e6;
// Per study: the page (python with matplotlib), the same study: about 4 s.
inline constexpr double study_page_seconds = 4.0;

// The unknowns of the scene's FEM (fem/mesh_count.hpp): its coarse mesh
// after the global refinements, in the formulation its material is solved
// in (the mixed one is Q2-Q1 whatever fem.degree says).
inline double fem_unknowns(const Scene& s) {
  const dem::DerivedNumbers d = dem::derive(s.dem);
  const fem::BoxScene box = fem_box_scene(s.dem);
  bool mixed = false;
  try {
    mixed = fem::solved_formulation(s.fem, fem::lattice_network(box)) == fem::Formulation::mixed;
  } catch (const fem::MaterialError&) {
    // the FEM stage will refuse the material; its cost is that of the displacement formulation's mesh
  }
  return fem::box_mesh_unknowns(fem::box_mesh_cells(s.fem, d.lx, d.ly, d.top_height), s.fem.degree, mixed,
                                s.fem.global_refinements);
}

struct RunCost {
  double dem = 0, cg = 0, fem = 0, other = run_fixed_seconds;  // other: start-up, files and the comparison
  double total() const { return dem + cg + fem + other; }
};

// The FEM solves of a run: the scene's material, the lattice's cubic solid
// (unless the material is that one) and the DEM's fitted isotropic solid
// (when the fitted nu is one; counted always). `fem_scaled`: the run's FEM
// stages but the fitted one are another run's scaled by the force
// (fem/linear_scaling.hpp), whose cost is in the other part.
inline int fem_solves(const Scene& s, bool fem_scaled) {
  if (fem_scaled) return 1;
  return s.fem.material == fem::Material::lattice ? 2 : 3;
}

// `settles`: false for a run that starts from another run's settled state.
inline RunCost estimate_run_cost(const Scene& s, bool settles = true, bool fem_scaled = false) {
  const dem::DerivedNumbers d = dem::derive(s.dem);
  const double particles = static_cast<double>(d.particles);
  RunCost c;
  if (s.dem.protocol.route == dem::Route::dynamics) {
    const double cap = static_cast<double>(s.dem.protocol.max_steps);
    c.dem = particles * ((settles ? std::min(dem_settle_steps, cap) : 0) + std::min(dem_response_steps, cap)) /
            dem_particle_steps_per_second;
  } else if (settles && s.dem.protocol.route != dem::Route::linear && s.dem.particle.size.spread > 0) {
    // Spread sizes: minimiser and auto settle by damped dynamics
    // (docs/static_routes.md), then respond statically.
    const double cap = static_cast<double>(s.dem.protocol.max_steps);
    c.dem = particles * (std::min(dem_settle_steps, cap) / dem_particle_steps_per_second +
                         dem_static_response_seconds_per_particle);
  } else {
    c.dem = particles * (settles ? dem_static_seconds_per_particle : dem_static_response_seconds_per_particle);
  }
  // Grid points of the planes written (base, layers, heights) and the
  // central slice.
  const double h = s.cg.spacing;
  double points = (d.lx / h + 1) * (d.ly / h + 1) *
                  (static_cast<double>(s.cg.base) + s.cg.layers.size() + s.cg.heights.size());
  if (s.cg.central_slice) points += (d.lx / h + 1) * (d.top_height / h + 1);
  c.cg = points * cg_seconds_per_point;
  c.other += points * compare_seconds_per_point;
  if (s.fem.enabled) c.fem = fem_solves(s, fem_scaled) * fem_unknowns(s) * fem_seconds_per_dof;
  return c;
}

}  // namespace cvd::app
