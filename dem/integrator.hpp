#pragma once
// Velocity Verlet for translation and rotation, operation for operation as
// LAMMPS fix nve/sphere (dtf = dt/2, I = 0.4 m R^2):
//   initial: v += dt/(2m) f;  x += dt v;  w += dt/(2 * 0.4 m R^2) T
//   final:   v += dt/(2m) f;  w += dt/(2 * 0.4 m R^2) T
#include "dem/particles.hpp"

namespace cvd::dem {

inline constexpr double sphere_inertia_factor = 0.4;  // I = 0.4 m R^2

// One particle's half kick, drift and spin kick (fix nve/sphere initial_integrate).
inline void initial_integrate_particle(Particles& p, int i, double dt) {
  const double dtv = dt, dtf = 0.5 * dt, dtfrotate = dtf / sphere_inertia_factor;
  const double dtfm = dtf / p.mass[i];
  p.vx[i] += dtfm * p.fx[i];
  p.vy[i] += dtfm * p.fy[i];
  p.vz[i] += dtfm * p.fz[i];
  p.x[i] += dtv * p.vx[i];
  p.y[i] += dtv * p.vy[i];
  p.z[i] += dtv * p.vz[i];
  const double dtirotate = dtfrotate / (p.radius[i] * p.radius[i] * p.mass[i]);
  p.wx[i] += dtirotate * p.tx[i];
  p.wy[i] += dtirotate * p.ty[i];
  p.wz[i] += dtirotate * p.tz[i];
}

// One particle's second half kick and spin kick (fix nve/sphere final_integrate).
inline void final_integrate_particle(Particles& p, int i, double dt) {
  const double dtf = 0.5 * dt, dtfrotate = dtf / sphere_inertia_factor;
  const double dtfm = dtf / p.mass[i];
  p.vx[i] += dtfm * p.fx[i];
  p.vy[i] += dtfm * p.fy[i];
  p.vz[i] += dtfm * p.fz[i];
  const double dtirotate = dtfrotate / (p.radius[i] * p.radius[i] * p.mass[i]);
  p.wx[i] += dtirotate * p.tx[i];
  p.wy[i] += dtirotate * p.ty[i];
  p.wz[i] += dtirotate * p.tz[i];
}

inline void initial_integrate(Particles& p, double dt, int threads) {
  const int n = static_cast<int>(p.size());
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int i = 0; i < n; ++i) initial_integrate_particle(p, i, dt);
}

inline void final_integrate(Particles& p, double dt, int threads) {
  const int n = static_cast<int>(p.size());
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int i = 0; i < n; ++i) final_integrate_particle(p, i, dt);
}

}  // namespace cvd::dem
