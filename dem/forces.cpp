#include "dem/forces.hpp"

#include <algorithm>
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

double pair_forces(const Particles& p, PairList& pl, const law::Params& lp, bool update,
                   int begin, int end, double* fx, double* fy, double* fz, double* tx,
                   double* ty, double* tz) {
  double max_overlap = 0;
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
  // Equal masses (the reference scenes): m_eff once, by the same formula.
  bool uniform = true;
  for (int i = begin; i < end && uniform; ++i) uniform = m[i] == m[begin];
  for (int e = begin < end ? off[begin] : 0; uniform && e < (begin < end ? off[end] : 0); ++e)
    uniform = m[nbr[e]] == m[begin];
  const double meff_uniform = begin < end ? law::effective_mass(m[begin], m[begin]) : 0;
  for (int i = begin; i < end; ++i) {
    const double xi = x[i], yi = y[i], zi = z[i], radi = rad[i];
    double fxi = 0, fyi = 0, fzi = 0, txi = 0, tyi = 0, tzi = 0;
    for (int e = off[i]; e < off[i + 1]; ++e) {
      const int j = nbr[e];
      const double dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
      const double rsq = dx * dx + dy * dy + dz * dz;
      const double radj = rad[j], radsum = radi + radj;
      double* s = shear + 3 * static_cast<std::size_t>(e);
      if (rsq >= radsum * radsum) {
        s[0] = s[1] = s[2] = 0.0;
        continue;
      }
      law::Geometry g{dx, dy, dz, rsq, 0, 0, 0};
      g.r = std::sqrt(rsq);
      g.rinv = 1.0 / g.r;
      g.rsqinv = 1.0 / rsq;
      max_overlap = std::max(max_overlap, radsum - g.r);
      const law::Vec wr =
          law::rotation_rate(radi, wx[i], wy[i], wz[i], radj, wx[j], wy[j], wz[j], g);
      const double meff = uniform ? meff_uniform : law::effective_mass(m[i], m[j]);
      const law::Result r = law::evaluate(lp, g, radsum, meff, vx[i] - vx[j], vy[i] - vy[j],
                                          vz[i] - vz[j], wr.x, wr.y, wr.z, s, update);
      fxi += r.fx;
      fyi += r.fy;
      fzi += r.fz;
      txi -= radi * r.tor1;
      tyi -= radi * r.tor2;
      tzi -= radi * r.tor3;
      fx[j] -= r.fx;
      fy[j] -= r.fy;
      fz[j] -= r.fz;
      tx[j] -= radj * r.tor1;
      ty[j] -= radj * r.tor2;
      tz[j] -= radj * r.tor3;
    }
    fx[i] += fxi;
    fy[i] += fyi;
    fz[i] += fzi;
    tx[i] += txi;
    ty[i] += tyi;
    tz[i] += tzi;
  }
  return max_overlap;
}

double body_forces(Particles& p, NeighbourList& nl, const ForceField& ff, bool update, int i) {
  double max_overlap = 0;
  const unsigned mask = nl.wall_mask()[static_cast<std::size_t>(i)];
  if (mask) {
    const double radi = p.radius[i];
    for (int w = 0; w < wall_count; ++w) {
      if (!(mask & (1u << w))) continue;
      const auto d = wall_offset(ff.planes[w], p.x[i], p.y[i], p.z[i]);
      const double rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
      double* s = &nl.walls()[w].shear[3 * static_cast<std::size_t>(i)];
      if (rsq > radi * radi) {
        s[0] = s[1] = s[2] = 0.0;
        continue;
      }
      const law::Geometry g = law::make_geometry(d[0], d[1], d[2]);
      max_overlap = std::max(max_overlap, radi - g.r);
      const law::Vec wr = law::rotation_rate_wall(radi, p.wx[i], p.wy[i], p.wz[i], g);
      const law::Result r = law::evaluate(ff.wall[w], g, radi, p.mass[i], p.vx[i], p.vy[i],
                                          p.vz[i], wr.x, wr.y, wr.z, s, update);
      p.fx[i] += r.fx;
      p.fy[i] += r.fy;
      p.fz[i] += r.fz;
      p.tx[i] -= radi * r.tor1;
      p.ty[i] -= radi * r.tor2;
      p.tz[i] -= radi * r.tor3;
    }
  }
  // Gravity (LAMMPS fix gravity: f_z += m * (-g)), then the load (fix addforce).
  p.fz[i] += p.mass[i] * -ff.gravity;
  if (p.fext_z[i] != 0.0) p.fz[i] += p.fext_z[i];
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
  for (int i = 0; i < np; ++i)
    stats.max_overlap = std::max(stats.max_overlap, body_forces(p, nl, ff, update, i));
  return stats;
}

}  // namespace cvd::dem
