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

namespace {

// Pair contacts of particles [begin, end) into the given arrays.
double pair_forces(const Particles& p, PairList& pl, const law::Params& lp, bool update,
                   int begin, int end, double* fx, double* fy, double* fz, double* tx,
                   double* ty, double* tz) {
  double max_overlap = 0;
  const double* x = p.x.data();
  const double* y = p.y.data();
  const double* z = p.z.data();
  const double* rad = p.radius.data();
  const double* m = p.mass.data();
  for (int i = begin; i < end; ++i) {
    const double xi = x[i], yi = y[i], zi = z[i], radi = rad[i];
    double fxi = 0, fyi = 0, fzi = 0, txi = 0, tyi = 0, tzi = 0;
    for (int e = pl.offset[i]; e < pl.offset[i + 1]; ++e) {
      const int j = pl.j[e];
      const double dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
      const double rsq = dx * dx + dy * dy + dz * dz;
      const double radj = rad[j], radsum = radi + radj;
      double* s = &pl.shear[3 * static_cast<std::size_t>(e)];
      if (rsq >= radsum * radsum) {
        s[0] = s[1] = s[2] = 0.0;
        continue;
      }
      law::Geometry g{dx, dy, dz, rsq, 0, 0, 0};
      g.r = std::sqrt(rsq);
      g.rinv = 1.0 / g.r;
      g.rsqinv = 1.0 / rsq;
      max_overlap = std::max(max_overlap, radsum - g.r);
      const law::Vec wr = law::rotation_rate(radi, p.wx[i], p.wy[i], p.wz[i], radj, p.wx[j],
                                             p.wy[j], p.wz[j], g);
      const double meff = law::effective_mass(m[i], m[j]);
      const law::Result r =
          law::evaluate(lp, g, radsum, meff, p.vx[i] - p.vx[j], p.vy[i] - p.vy[j],
                        p.vz[i] - p.vz[j], wr.x, wr.y, wr.z, s, update);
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

}  // namespace

ForceStats compute_forces(Particles& p, NeighbourList& nl, const ForceField& ff, bool update,
                          ForceScratch& scratch) {
  const int np = static_cast<int>(p.size());
  const int nt = std::max(1, scratch.threads);
  ForceStats stats;
  PairList& pl = nl.pairs();

  if (nt == 1) {
    std::fill(p.fx.begin(), p.fx.end(), 0.0);
    std::fill(p.fy.begin(), p.fy.end(), 0.0);
    std::fill(p.fz.begin(), p.fz.end(), 0.0);
    std::fill(p.tx.begin(), p.tx.end(), 0.0);
    std::fill(p.ty.begin(), p.ty.end(), 0.0);
    std::fill(p.tz.begin(), p.tz.end(), 0.0);
    stats.max_overlap = pair_forces(p, pl, ff.pair, update, 0, np, p.fx.data(), p.fy.data(),
                                    p.fz.data(), p.tx.data(), p.ty.data(), p.tz.data());
  } else {
    if (static_cast<int>(scratch.buf.size()) != nt ||
        scratch.buf[0].size() != 6 * static_cast<std::size_t>(np))
      scratch.buf.assign(static_cast<std::size_t>(nt),
                         std::vector<double>(6 * static_cast<std::size_t>(np)));
    // Contacts split into equal blocks of i; each thread's block writes only
    // its own buffer (j may belong to another block).
    std::vector<double> overlap(static_cast<std::size_t>(nt), 0.0);
#pragma omp parallel num_threads(nt)
    {
      const int t = omp_get_thread_num();
      double* b = scratch.buf[t].data();
      std::fill(b, b + 6 * static_cast<std::size_t>(np), 0.0);
      const int begin = static_cast<int>(static_cast<long>(np) * t / nt);
      const int end = static_cast<int>(static_cast<long>(np) * (t + 1) / nt);
      overlap[t] = pair_forces(p, pl, ff.pair, update, begin, end, b, b + np, b + 2 * np,
                               b + 3 * np, b + 4 * np, b + 5 * np);
#pragma omp barrier
#pragma omp for schedule(static)
      for (int i = 0; i < np; ++i) {
        double s[6] = {0, 0, 0, 0, 0, 0};
        for (int u = 0; u < nt; ++u) {
          const double* q = scratch.buf[u].data();
          for (int c = 0; c < 6; ++c) s[c] += q[c * np + i];
        }
        p.fx[i] = s[0];
        p.fy[i] = s[1];
        p.fz[i] = s[2];
        p.tx[i] = s[3];
        p.ty[i] = s[4];
        p.tz[i] = s[5];
      }
    }
    for (double o : overlap) stats.max_overlap = std::max(stats.max_overlap, o);
  }

  // Walls (few particles; serial, in wall order as the LAMMPS fixes run).
  for (int w = 0; w < wall_count; ++w) {
    WallList& wl = nl.walls()[w];
    const law::Params& lp = ff.wall[w];
    for (int i : wl.near) {
      const auto d = wall_offset(ff.planes[w], p.x[i], p.y[i], p.z[i]);
      const double rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
      const double radi = p.radius[i];
      double* s = &wl.shear[3 * static_cast<std::size_t>(i)];
      if (rsq > radi * radi) {
        s[0] = s[1] = s[2] = 0.0;
        continue;
      }
      const law::Geometry g = law::make_geometry(d[0], d[1], d[2]);
      stats.max_overlap = std::max(stats.max_overlap, radi - g.r);
      const law::Vec wr = law::rotation_rate_wall(radi, p.wx[i], p.wy[i], p.wz[i], g);
      const law::Result r = law::evaluate(lp, g, radi, p.mass[i], p.vx[i], p.vy[i], p.vz[i],
                                          wr.x, wr.y, wr.z, s, update);
      p.fx[i] += r.fx;
      p.fy[i] += r.fy;
      p.fz[i] += r.fz;
      p.tx[i] -= radi * r.tor1;
      p.ty[i] -= radi * r.tor2;
      p.tz[i] -= radi * r.tor3;
    }
  }

  // Gravity (LAMMPS fix gravity: f_z += m * (-g)), then the load (fix addforce).
  const double zacc = -ff.gravity;
#pragma omp parallel for schedule(static) num_threads(nt)
  for (int i = 0; i < np; ++i) {
    p.fz[i] += p.mass[i] * zacc;
    if (p.fext_z[i] != 0.0) p.fz[i] += p.fext_z[i];
  }
  return stats;
}

}  // namespace cvd::dem
