#pragma once
// fix nve/sphere over a range of particles as vector loops, for the
// kernel's translation units (pair_kernel_body.hpp), which compile them for
// each instruction set; the engine calls them through pair_kernel.hpp.
// Per particle the operations of integrator.hpp.
#include <cstddef>

#include "dem/integrator.hpp"
#include "dem/neighbour_list.hpp"
#include "dem/pair_kernel.hpp"

namespace cvd::dem::detail {

// fix nve/sphere's initial integrate (integrator.hpp, the same operations)
// of particles [begin, end) as one vector loop, their records packed for the
// pair kernel; true when one of them moved more than the skin allows
// (squared displacement from the last build above trigger, or not finite).
inline bool initial_integrate_block(Particles& p, BodyRecords& records, const NeighbourList& nl,
                                    double trigger, double dt, int begin, int end) {
  const double dtv = dt, dtf = 0.5 * dt, dtfrotate = dtf / sphere_inertia_factor;
  double* __restrict x = p.x.data();
  double* __restrict y = p.y.data();
  double* __restrict z = p.z.data();
  double* __restrict vx = p.vx.data();
  double* __restrict vy = p.vy.data();
  double* __restrict vz = p.vz.data();
  double* __restrict wx = p.wx.data();
  double* __restrict wy = p.wy.data();
  double* __restrict wz = p.wz.data();
  const double* __restrict fx = p.fx.data();
  const double* __restrict fy = p.fy.data();
  const double* __restrict fz = p.fz.data();
  const double* __restrict tx = p.tx.data();
  const double* __restrict ty = p.ty.data();
  const double* __restrict tz = p.tz.data();
  const double* __restrict m = p.mass.data();
  const double* __restrict rad = p.radius.data();
  const double* __restrict x0 = nl.state_x0().data();
  const double* __restrict y0 = nl.state_y0().data();
  const double* __restrict z0 = nl.state_z0().data();
  double* __restrict rec = records.data();
  constexpr int W = BodyRecords::width;
  int moved = 0;
#pragma omp simd reduction(| : moved)
  for (int i = begin; i < end; ++i) {
    const double dtfm = dtf / m[i];
    vx[i] += dtfm * fx[i];
    vy[i] += dtfm * fy[i];
    vz[i] += dtfm * fz[i];
    x[i] += dtv * vx[i];
    y[i] += dtv * vy[i];
    z[i] += dtv * vz[i];
    const double dtirotate = dtfrotate / (rad[i] * rad[i] * m[i]);
    wx[i] += dtirotate * tx[i];
    wy[i] += dtirotate * ty[i];
    wz[i] += dtirotate * tz[i];
    const double dx = x[i] - x0[i], dy = y[i] - y0[i], dz = z[i] - z0[i];
    moved |= !(dx * dx + dy * dy + dz * dz <= trigger) ? 1 : 0;
  }
  // A second loop: with the strided stores in it the first would not vectorise.
  for (int i = begin; i < end; ++i) {
    double* r = rec + static_cast<std::ptrdiff_t>(W) * i;
    r[0] = x[i], r[1] = y[i], r[2] = z[i];
    r[3] = vx[i], r[4] = vy[i], r[5] = vz[i];
    r[6] = wx[i], r[7] = wy[i];
  }
  return moved != 0;
}

// fix nve/sphere's final integrate of particles [begin, end), one vector loop.
inline void final_integrate_block(Particles& p, double dt, int begin, int end) {
  const double dtf = 0.5 * dt, dtfrotate = dtf / sphere_inertia_factor;
  double* __restrict vx = p.vx.data();
  double* __restrict vy = p.vy.data();
  double* __restrict vz = p.vz.data();
  double* __restrict wx = p.wx.data();
  double* __restrict wy = p.wy.data();
  double* __restrict wz = p.wz.data();
  const double* __restrict fx = p.fx.data();
  const double* __restrict fy = p.fy.data();
  const double* __restrict fz = p.fz.data();
  const double* __restrict tx = p.tx.data();
  const double* __restrict ty = p.ty.data();
  const double* __restrict tz = p.tz.data();
  const double* __restrict m = p.mass.data();
  const double* __restrict rad = p.radius.data();
#pragma omp simd
  for (int i = begin; i < end; ++i) {
    const double dtfm = dtf / m[i];
    vx[i] += dtfm * fx[i];
    vy[i] += dtfm * fy[i];
    vz[i] += dtfm * fz[i];
    const double dtirotate = dtfrotate / (rad[i] * rad[i] * m[i]);
    wx[i] += dtirotate * tx[i];
    wy[i] += dtirotate * ty[i];
    wz[i] += dtirotate * tz[i];
  }
}


}  // namespace cvd::dem::detail
