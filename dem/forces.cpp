#include "dem/forces.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <omp.h>

namespace cvd::dem {

ForceField make_force_field(const DemConfig& c, double dt) {
  ForceField ff;
  auto params = [dt](const ContactParameters& l) {
    return law::Params{l.kn, l.kt, l.gamma_n, l.gamma_t, l.mu, dt};
  };
  ff.pair = params(c.contact);
  for (int w = 0; w < wall_count; ++w) ff.wall[w] = params(c.wall[w]);
  ff.planes = box_walls(c);
  ff.gravity = c.protocol.gravity;
  return ff;
}

namespace {

// The half list one contact at a time, law::pair_contact per entry, forces added
// in list order (i side and j side). The time step uses the vector kernel
// of pair_kernel.hpp instead; this serial path serves setup calls and the
// static routes.
template <bool Update, bool Uniform>
double pair_forces_impl(const Particles& p, PairList& pl, const law::Params& lp, int begin,
                        int end, const ForceArrays& out) {
  const double* x = p.x.data();
  const double* y = p.y.data();
  const double* z = p.z.data();
  const double* rad = p.radius.data();
  const double* m = p.mass.data();
  // Equal spheres (Uniform, the reference scenes): one radius, and m_eff once
  // by the same formula (the same value as the per-pair one).
  const double meff_uniform = law::effective_mass(m[begin], m[begin]);
  const double rad_uniform = rad[begin];
  double max_overlap = 0;
  for (int i = begin; i < end; ++i) {
    double fxi = 0, fyi = 0, fzi = 0, txi = 0, tyi = 0, tzi = 0;
    const double radi = Uniform ? rad_uniform : rad[i];
    for (int e = pl.offset[i]; e < pl.offset[i + 1]; ++e) {
      const int j = pl.j[e];
      double* shear = &pl.shear[3 * static_cast<std::size_t>(e)];
      const double radj = Uniform ? rad_uniform : rad[j];
      const double meff = Uniform ? meff_uniform : law::effective_mass(m[i], m[j]);
      law::Vec s{shear[0], shear[1], shear[2]};
      const law::Result res = law::pair_contact<law::Scalar, Update>(
          lp, x[i] - x[j], y[i] - y[j], z[i] - z[j], radi, radj, meff,
          {p.vx[i] - p.vx[j], p.vy[i] - p.vy[j], p.vz[i] - p.vz[j]}, {p.wx[i], p.wy[i], p.wz[i]},
          {p.wx[j], p.wy[j], p.wz[j]}, s);
      shear[0] = s.x, shear[1] = s.y, shear[2] = s.z;
      if (!res.touching) continue;
      max_overlap = std::max(max_overlap, res.overlap);
      fxi += res.fx;
      fyi += res.fy;
      fzi += res.fz;
      txi -= radi * res.tor1;
      tyi -= radi * res.tor2;
      tzi -= radi * res.tor3;
      out.fx[j] -= res.fx;
      out.fy[j] -= res.fy;
      out.fz[j] -= res.fz;
      out.tx[j] -= radj * res.tor1;
      out.ty[j] -= radj * res.tor2;
      out.tz[j] -= radj * res.tor3;
    }
    out.fx[i] += fxi;
    out.fy[i] += fyi;
    out.fz[i] += fzi;
    out.tx[i] += txi;
    out.ty[i] += tyi;
    out.tz[i] += tzi;
  }
  return max_overlap;
}

}  // namespace

double pair_forces(const Particles& p, PairList& pl, const law::Params& lp, bool update,
                   int begin, int end, double* fx, double* fy, double* fz, double* tx,
                   double* ty, double* tz) {
  if (begin >= end) return 0;
  const ForceArrays out{fx, fy, fz, tx, ty, tz};
  // Equal spheres everywhere (the reference scenes) take the uniform kernel.
  const double* m = p.mass.data();
  const double* rad = p.radius.data();
  const std::size_t np = p.size();
  bool uniform = true;
  for (std::size_t i = 0; i < np; ++i) uniform &= (m[i] == m[0]) & (rad[i] == rad[0]);
  if (update)
    return uniform ? pair_forces_impl<true, true>(p, pl, lp, begin, end, out)
                   : pair_forces_impl<true, false>(p, pl, lp, begin, end, out);
  return uniform ? pair_forces_impl<false, true>(p, pl, lp, begin, end, out)
                 : pair_forces_impl<false, false>(p, pl, lp, begin, end, out);
}

namespace {

// Wall w on particle i (listed near it): LAMMPS fix wall/gran, added to p.f
// and p.t; returns the overlap (0 when not touching, which clears the history).
double wall_force(Particles& p, WallList& wl, const law::Params& lp, const WallPlane& plane,
                  bool update, int i) {
  const double radi = p.radius[i];
  const auto d = wall_offset(plane, p.x[i], p.y[i], p.z[i]);
  double* shear = &wl.shear[3 * static_cast<std::size_t>(i)];
  law::Vec s{shear[0], shear[1], shear[2]};
  const law::Vec v{p.vx[i], p.vy[i], p.vz[i]}, w{p.wx[i], p.wy[i], p.wz[i]};
  const law::Result r =
      update ? law::wall_contact<law::Scalar, true>(lp, d[0], d[1], d[2], radi, p.mass[i], v, w, s)
             : law::wall_contact<law::Scalar, false>(lp, d[0], d[1], d[2], radi, p.mass[i], v, w, s);
  shear[0] = s.x, shear[1] = s.y, shear[2] = s.z;
  if (!r.touching) return 0;
  p.fx[i] += r.fx;
  p.fy[i] += r.fy;
  p.fz[i] += r.fz;
  p.tx[i] -= radi * r.tor1;
  p.ty[i] -= radi * r.tor2;
  p.tz[i] -= radi * r.tor3;
  return r.overlap;
}

// Gravity (LAMMPS fix gravity: f_z += m * (-g)), then the load (fix addforce).
inline void gravity_and_load(Particles& p, double gravity, int i) {
  p.fz[i] += p.mass[i] * -gravity;
  if (p.fext_z[i] != 0.0) p.fz[i] += p.fext_z[i];
}

}  // namespace

double body_forces(Particles& p, NeighbourList& nl, const ForceField& ff, bool update, int i) {
  double max_overlap = 0;
  const unsigned mask = nl.wall_mask()[static_cast<std::size_t>(i)];
  for (int w = 0; mask && w < wall_count; ++w)
    if (mask & (1u << w))
      max_overlap =
          std::max(max_overlap, wall_force(p, nl.walls()[w], ff.wall[w], ff.planes[w], update, i));
  gravity_and_load(p, ff.gravity, i);
  return max_overlap;
}

double body_forces(Particles& p, NeighbourList& nl, const ForceField& ff, bool update,
                   int begin, int end) {
  // Per particle the same additions in the same order as body_forces(i):
  // each wall in wall order, then gravity and the load; but only the
  // particles listed near a wall visit it.
  double max_overlap = 0;
  for (int w = 0; w < wall_count; ++w) {
    WallList& wl = nl.walls()[w];
    const auto lo = std::lower_bound(wl.near.begin(), wl.near.end(), begin);
    const auto hi = std::lower_bound(lo, wl.near.end(), end);
    for (auto it = lo; it != hi; ++it)
      max_overlap = std::max(max_overlap, wall_force(p, wl, ff.wall[w], ff.planes[w], update, *it));
  }
  gravity_and_load(p, ff.gravity, begin, end);
  return max_overlap;
}

void gravity_and_load(Particles& p, double gravity, int begin, int end) {
  for (int i = begin; i < end; ++i) gravity_and_load(p, gravity, i);
}

ForceStats compute_forces(Particles& p, NeighbourList& nl, const ForceField& ff, bool update,
                          ForceScratch&) {
  // The serial path (setup calls and one thread); Engine::run has the
  // threaded one, which adds the same terms per particle in the same order.
  const int np = static_cast<int>(p.size());
  ForceStats stats;
  for (auto* v : {&p.fx, &p.fy, &p.fz, &p.tx, &p.ty, &p.tz}) std::fill(v->begin(), v->end(), 0.0);
  stats.max_overlap = pair_forces(p, nl.pairs(), ff.pair, update, 0, np, p.fx.data(),
                                  p.fy.data(), p.fz.data(), p.tx.data(), p.ty.data(),
                                  p.tz.data());
  stats.max_overlap = std::max(stats.max_overlap, body_forces(p, nl, ff, update, 0, np));
  return stats;
}

}  // namespace cvd::dem
