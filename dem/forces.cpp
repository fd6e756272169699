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

// Contacts are evaluated in chunks of this many list entries: first every
// entry's law in one branch-free loop that the compiler vectorises (gathers
// of the two bodies, selects for the cap), then the forces are added in list
// order by a scalar loop. The arithmetic of each entry is the law's, operation
// for operation (law::evaluate), and the additions happen in the order of the
// per-pair loop, so the result is the same bit for bit as evaluating one
// contact at a time.
constexpr int chunk = 128;

struct ChunkResults {
  alignas(64) double fx[chunk], fy[chunk], fz[chunk];
  alignas(64) double t1[chunk], t2[chunk], t3[chunk];  // (d x F_t) / r
  alignas(64) double overlap[chunk];                    // 0 where not touching
  alignas(64) int owner[chunk];                         // i of the entry
  alignas(64) unsigned char touching[chunk];
};

template <bool Update, bool Uniform>
double pair_forces_impl(const Particles& p, PairList& pl, const law::Params& lp, int begin,
                        int end, const ForceArrays& out, const ForceArrays& overflow,
                        int split) {
  double* __restrict fx = out.fx;
  double* __restrict fy = out.fy;
  double* __restrict fz = out.fz;
  double* __restrict tx = out.tx;
  double* __restrict ty = out.ty;
  double* __restrict tz = out.tz;
  const double* __restrict x = p.x.data();
  const double* __restrict y = p.y.data();
  const double* __restrict z = p.z.data();
  const double* __restrict rad = p.radius.data();
  const double* __restrict m = p.mass.data();
  const double* __restrict vx = p.vx.data();
  const double* __restrict vy = p.vy.data();
  const double* __restrict vz = p.vz.data();
  const double* __restrict wx = p.wx.data();
  const double* __restrict wy = p.wy.data();
  const double* __restrict wz = p.wz.data();
  const int* __restrict off = pl.offset.data();
  const int* __restrict nbr = pl.j.data();
  double* __restrict shear = pl.shear.data();
  const int e_begin = off[begin], e_end = off[end];
  // Equal spheres (Uniform, the reference scenes): one radius, and m_eff once
  // by the same formula (the same value as the per-pair one).
  const double meff_uniform = law::effective_mass(m[begin], m[begin]);
  const double rad_uniform = rad[begin];

  ChunkResults c;
  double max_overlap = 0;
  int cur = begin;  // particle whose own sums are open
  double fxi = 0, fyi = 0, fzi = 0, txi = 0, tyi = 0, tzi = 0;
  auto close_particle = [&]() {
    fx[cur] += fxi;
    fy[cur] += fyi;
    fz[cur] += fzi;
    tx[cur] += txi;
    ty[cur] += tyi;
    tz[cur] += tzi;
    fxi = fyi = fzi = txi = tyi = tzi = 0;
    ++cur;
  };
  int owner = begin;
  for (int e0 = e_begin; e0 < e_end; e0 += chunk) {
    const int n = std::min(chunk, e_end - e0);
    for (int k = 0; k < n; ++owner) {
      const int stop = std::min(off[owner + 1] - e0, n);  // owner's entries end here
      for (; k < stop; ++k) c.owner[k] = owner;
      if (off[owner + 1] - e0 > n) break;  // owner goes on in the next chunk
    }
#if !defined(__AVX512F__)
    // Without AVX-512's gathers (CVD_NATIVE off) the vector loop below does
    // not pay (SSE2's emulated gathers made it 20% slower): law::evaluate,
    // one contact at a time.
    for (int k = 0; k < n; ++k) {
      const int e = e0 + k, i = c.owner[k], j = nbr[e];
      const double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
      const double rsq = dx * dx + dy * dy + dz * dz;
      const double radi = Uniform ? rad_uniform : rad[i], radj = Uniform ? rad_uniform : rad[j];
      c.touching[k] = rsq < (radi + radj) * (radi + radj);
      if (!c.touching[k]) {
        shear[3 * e] = shear[3 * e + 1] = shear[3 * e + 2] = 0.0;
        continue;
      }
      const law::Geometry g = law::make_geometry(dx, dy, dz);
      const law::Vec wr = law::rotation_rate(radi, wx[i], wy[i], wz[i], radj, wx[j], wy[j], wz[j], g);
      const double meff = Uniform ? meff_uniform : law::effective_mass(m[i], m[j]);
      const law::Result res = law::evaluate(lp, g, radi + radj, meff, vx[i] - vx[j], vy[i] - vy[j],
                                            vz[i] - vz[j], wr.x, wr.y, wr.z, shear + 3 * e, Update);
      c.fx[k] = res.fx;
      c.fy[k] = res.fy;
      c.fz[k] = res.fz;
      c.t1[k] = res.tor1;
      c.t2[k] = res.tor2;
      c.t3[k] = res.tor3;
      c.overlap[k] = radi + radj - g.r;
    }
#else
    // The law of every entry (law::evaluate, written out branch-free).
    const double kn = lp.kn, kt = lp.kt, gamma_n = lp.gamma_n, gamma_t = lp.gamma_t,
                 mu = lp.mu, dt = lp.dt;
#pragma omp simd
    for (int k = 0; k < n; ++k) {
      const int e = e0 + k, i = c.owner[k], j = nbr[e];
      const double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
      const double rsq = dx * dx + dy * dy + dz * dz;
      const double radi = Uniform ? rad_uniform : rad[i], radj = Uniform ? rad_uniform : rad[j];
      const double radsum = radi + radj;
      const bool touching = rsq < radsum * radsum;
      const double r = std::sqrt(rsq);
      const double rinv = 1.0 / r;
      const double rsqinv = 1.0 / rsq;
      const double wr1 = (radi * wx[i] + radj * wx[j]) * rinv;
      const double wr2 = (radi * wy[i] + radj * wy[j]) * rinv;
      const double wr3 = (radi * wz[i] + radj * wz[j]) * rinv;
      const double meff = Uniform ? meff_uniform : m[i] * m[j] / (m[i] + m[j]);
      const double vr1 = vx[i] - vx[j], vr2 = vy[i] - vy[j], vr3 = vz[i] - vz[j];
      // Normal: spring minus dashpot, as a coefficient of d.
      const double vnnr = vr1 * dx + vr2 * dy + vr3 * dz;
      const double damp = meff * gamma_n * vnnr * rsqinv;
      const double ccel = kn * (radsum - r) * rinv - damp;
      // Tangential velocity at the contact.
      const double vt1 = vr1 - dx * vnnr * rsqinv;
      const double vt2 = vr2 - dy * vnnr * rsqinv;
      const double vt3 = vr3 - dz * vnnr * rsqinv;
      const double vtr1 = vt1 - (dz * wr2 - dy * wr3);
      const double vtr2 = vt2 - (dx * wr3 - dz * wr1);
      const double vtr3 = vt3 - (dy * wr1 - dx * wr2);
      // History: increment, |s|^2, projection (law::advance_history).
      double s0 = shear[3 * e], s1 = shear[3 * e + 1], s2 = shear[3 * e + 2];
      if (Update) {
        s0 += vtr1 * dt;
        s1 += vtr2 * dt;
        s2 += vtr3 * dt;
      }
      const double shrmag_sq = s0 * s0 + s1 * s1 + s2 * s2;
      double rsht = s0 * dx + s1 * dy + s2 * dz;
      rsht *= rsqinv;
      if (Update) {
        s0 -= rsht * dx;
        s1 -= rsht * dy;
        s2 -= rsht * dz;
      }
      // Tangential spring and dashpot, then the Coulomb cap (law::coulomb_cap:
      // its early exit below (1 - 1e-12) fn^2 decides as fsmag > fn does).
      double fs1 = -(kt * s0 + meff * gamma_t * vtr1);
      double fs2 = -(kt * s1 + meff * gamma_t * vtr2);
      double fs3 = -(kt * s2 + meff * gamma_t * vtr3);
      const double fsmag = std::sqrt(fs1 * fs1 + fs2 * fs2 + fs3 * fs3);
      const double fn = mu * std::fabs(ccel * r);
      const bool sliding = fsmag > fn;
      const bool history = shrmag_sq != 0.0;
      const double ratio = fn / fsmag;
      const double cd = meff * gamma_t;
      const double c1 = cd * vtr1 / kt, c2 = cd * vtr2 / kt, c3 = cd * vtr3 / kt;
      const bool rescale = sliding && history;
      s0 = rescale ? ratio * (s0 + c1) - c1 : s0;
      s1 = rescale ? ratio * (s1 + c2) - c2 : s1;
      s2 = rescale ? ratio * (s2 + c3) - c3 : s2;
      fs1 = sliding ? (history ? fs1 * ratio : 0.0) : fs1;
      fs2 = sliding ? (history ? fs2 * ratio : 0.0) : fs2;
      fs3 = sliding ? (history ? fs3 * ratio : 0.0) : fs3;
      // A pair not touching loses its history.
      shear[3 * e] = touching ? s0 : 0.0;
      shear[3 * e + 1] = touching ? s1 : 0.0;
      shear[3 * e + 2] = touching ? s2 : 0.0;
      c.fx[k] = dx * ccel + fs1;
      c.fy[k] = dy * ccel + fs2;
      c.fz[k] = dz * ccel + fs3;
      c.t1[k] = rinv * (dy * fs3 - dz * fs2);
      c.t2[k] = rinv * (dz * fs1 - dx * fs3);
      c.t3[k] = rinv * (dx * fs2 - dy * fs1);
      c.overlap[k] = touching ? radsum - r : 0.0;
      c.touching[k] = touching;
    }
#endif
    // Sums in list order, as the one-contact-at-a-time loop adds them.
    for (int k = 0; k < n; ++k) {
      if (!c.touching[k]) continue;
      while (cur < c.owner[k]) close_particle();
      max_overlap = std::max(max_overlap, c.overlap[k]);
      const int j = nbr[e0 + k];
      const double radi = Uniform ? rad_uniform : rad[cur], radj = Uniform ? rad_uniform : rad[j];
      fxi += c.fx[k];
      fyi += c.fy[k];
      fzi += c.fz[k];
      txi -= radi * c.t1[k];
      tyi -= radi * c.t2[k];
      tzi -= radi * c.t3[k];
      if (j < split) {
        fx[j] -= c.fx[k];
        fy[j] -= c.fy[k];
        fz[j] -= c.fz[k];
        tx[j] -= radj * c.t1[k];
        ty[j] -= radj * c.t2[k];
        tz[j] -= radj * c.t3[k];
      } else {
        const int q = j - split;
        overflow.fx[q] -= c.fx[k];
        overflow.fy[q] -= c.fy[k];
        overflow.fz[q] -= c.fz[k];
        overflow.tx[q] -= radj * c.t1[k];
        overflow.ty[q] -= radj * c.t2[k];
        overflow.tz[q] -= radj * c.t3[k];
      }
    }
  }
  while (cur < end) close_particle();
  return max_overlap;
}

}  // namespace

double pair_forces(const Particles& p, PairList& pl, const law::Params& lp, bool update,
                   int begin, int end, const ForceArrays& out, const ForceArrays& overflow,
                   int split) {
  if (begin >= end) return 0;
  // Equal spheres everywhere (the reference scenes) take the uniform kernel.
  const double* m = p.mass.data();
  const double* rad = p.radius.data();
  const std::size_t np = p.size();
  bool uniform = true;
  for (std::size_t i = 0; i < np; ++i) uniform &= (m[i] == m[0]) & (rad[i] == rad[0]);
  if (update)
    return uniform ? pair_forces_impl<true, true>(p, pl, lp, begin, end, out, overflow, split)
                   : pair_forces_impl<true, false>(p, pl, lp, begin, end, out, overflow, split);
  return uniform ? pair_forces_impl<false, true>(p, pl, lp, begin, end, out, overflow, split)
                 : pair_forces_impl<false, false>(p, pl, lp, begin, end, out, overflow, split);
}

double pair_forces(const Particles& p, PairList& pl, const law::Params& lp, bool update,
                   int begin, int end, double* fx, double* fy, double* fz, double* tx,
                   double* ty, double* tz) {
  const ForceArrays out{fx, fy, fz, tx, ty, tz};
  return pair_forces(p, pl, lp, update, begin, end, out, out,
                     std::numeric_limits<int>::max());
}

namespace {

// Wall w on particle i (listed near it): LAMMPS fix wall/gran, added to p.f
// and p.t; returns the overlap (0 when not touching, which clears the history).
double wall_force(Particles& p, WallList& wl, const law::Params& lp, const WallPlane& plane,
                  bool update, int i) {
  const double radi = p.radius[i];
  const auto d = wall_offset(plane, p.x[i], p.y[i], p.z[i]);
  const double rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  double* s = &wl.shear[3 * static_cast<std::size_t>(i)];
  if (rsq > radi * radi) {
    s[0] = s[1] = s[2] = 0.0;
    return 0;
  }
  const law::Geometry g = law::make_geometry(d[0], d[1], d[2]);
  const law::Vec wr = law::rotation_rate_wall(radi, p.wx[i], p.wy[i], p.wz[i], g);
  const law::Result r = law::evaluate(lp, g, radi, p.mass[i], p.vx[i], p.vy[i], p.vz[i], wr.x,
                                      wr.y, wr.z, s, update);
  p.fx[i] += r.fx;
  p.fy[i] += r.fy;
  p.fz[i] += r.fz;
  p.tx[i] -= radi * r.tor1;
  p.ty[i] -= radi * r.tor2;
  p.tz[i] -= radi * r.tor3;
  return radi - g.r;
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
  for (int i = begin; i < end; ++i) gravity_and_load(p, ff.gravity, i);
  return max_overlap;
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
