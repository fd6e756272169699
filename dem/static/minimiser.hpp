#pragma once
// The static minimiser (docs/static_routes.md): Newton's method on the full static
// equilibrium of the DEM, sum of forces and torques = 0 on every particle,
// evaluated by the DEM's own force call (dem/forces.hpp) at rest.
//
// The unknowns are the particle positions and the tangential histories of
// the contacts, exactly what the engine stores, so the end state is a DEM
// state that damped dynamics holds at rest. One step:
//   1. forces and torques of the current state (compute_forces, no history
//      update; the Coulomb cap rescales a history beyond the limit, as in
//      LAMMPS' setup call);
//   2. the Jacobian is the linearised contact law (contact_stiffness.hpp) over
//      the active set: overlapping contacts, and touching ones within
//      gap_tolerance (contacts about to close); sticking contacts with k_t,
//      those at the Coulomb limit (|F_t| = mu F_n) without;
//   3. K du = residual, solved with the factor of K's symmetric part
//      (network_solver.hpp; refactorised when the active set changes or the
//      residual falls slowly, reused otherwise: a quasi-Newton step);
//   4. positions += du; the history of every contact that was closed takes
//      the tangential displacement of the step, ds = P du_ij - (R_i dth_i +
//      R_j dth_j) x n, and is projected onto the new tangent plane, the same
//      update LAMMPS makes with v_t dt; contacts that open lose their history
//      in the next force call (as in LAMMPS), contacts that close start at 0;
//   5. backtracking: a step that raises the residual is halved.
// Converged when the largest net force is below force_tol [mg] and the
// largest net torque below force_tol d.
// Measured (tests/static/minimiser_test.cpp, static-s2 notes): converges in
// a handful of iterations without friction, from the lattice as for a
// response; with friction from the lattice the first step opens and slides
// hundreds of contacts and leaves mechanisms (the route settles by FIRE),
// while a frictional response from a settled state converges.
#include <string>
#include <vector>

#include "dem/engine.hpp"

namespace cvd::dem {

struct MinimiserOptions {
  double force_tol = 1e-6;       // [mg]
  int max_iterations = 80;
  double gap_tolerance = 1e-9;   // [d]
  double refactor_ratio = 0.3;   // refactorise when a step reduces the residual by less
  double max_step = 1e-3;        // largest particle displacement of one iteration [d]
  int load_steps = 1;            // equal increments of gravity and load
  double gravity_start = 0;      // fraction of gravity already carried at the start (1: a response)
};

struct MinimiserResult {
  bool converged = false;
  std::string reason;              // why it stopped without converging
  int iterations = 0, factorisations = 0, halvings = 0;
  double max_force = 0, max_torque = 0;  // at the end, DEM force evaluation [mg], [mgd]
  double initial_max_force = 0;
  long pair_contacts = 0, wall_contacts = 0, sliding = 0;  // final closed contacts
  long opened = 0, closed = 0;     // contacts that opened / closed over the iterations
  long unknowns = 0;
  double seconds = 0, factorise_seconds = 0;
  std::vector<double> history;     // largest net force after each iteration [mg]
};

// Relaxes the engine's state in place (velocities set to zero). The external
// load is whatever the particles' fext_z holds. On failure the state is the
// last iterate; the caller restores what it saved if it falls back.
MinimiserResult minimise(Engine& e, const MinimiserOptions& options);

// The forces and torques of the engine's current state at rest, by the DEM's
// own force call: {largest |f_i| [mg], largest |t_i| [mgd]}.
std::pair<double, double> static_residual(Engine& e);

}  // namespace cvd::dem
