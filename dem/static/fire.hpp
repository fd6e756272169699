#pragma once
// FIRE with rotations (Bitzek, Koskinen, Gähler, Moseler, Gumbsch, PRL 97,
// 170201 (2006)) on the DEM's own integrator: velocity-Verlet steps of the
// engine (contact damping included, histories advanced by v_t dt as in any
// DEM step), with the FIRE mixing after each step,
//   P = F.v + T.w;  P > 0: v <- (1 - a) v + a |v| F/|F|, w likewise with T;
//                          after n_min such steps a <- a f_alpha;
//   P <= 0: v = w = 0, a = a_start,
// translations and rotations mixed separately (their units differ). The
// time step is fixed (the engine's): the caller builds the engine with a dt
// near the stability bound. Converged when the largest net force is below
// force_tol [mg] and the largest torque below force_tol d.
#include <cstdint>
#include <string>

#include "dem/engine.hpp"

namespace cvd::dem {

struct FireOptions {
  double force_tol = 1e-6;
  std::int64_t max_steps = 200000;
  int check_every = 50;
  double alpha_start = 0.1, f_alpha = 0.99;
  int n_min = 5;
};

struct FireResult {
  bool converged = false;
  std::string reason;
  std::int64_t steps = 0, restarts = 0;
  double max_force = 0, max_torque = 0, seconds = 0;
};

FireResult fire_relax(Engine& e, const FireOptions& o);

// FIRE on a copy of e's state in an engine of time step dt_factor * dt (the
// dynamics' dt is t_c/50, about 0.06 of the stability bound), the end state
// (positions, histories; velocities zeroed) copied back into e.
FireResult fire_relax_scaled(Engine& e, const DemConfig& c, double dt_factor, const FireOptions& o);

}  // namespace cvd::dem
