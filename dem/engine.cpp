#include "dem/engine.hpp"

#include <algorithm>
#include <cmath>
#include <omp.h>

#include "dem/integrator.hpp"

namespace cvd::dem {

int effective_threads(int requested, std::size_t particles) {
  const int wanted = requested > 0 ? requested : omp_get_max_threads();
  const int useful = static_cast<int>(std::max<std::size_t>(1, particles / 2000));
  return std::max(1, std::min(wanted, useful));
}

Engine::Engine(const DemConfig& c, Particles initial, int threads)
    : config_(c),
      dt_(c.protocol.dt),
      threads_(threads > 0 ? threads : omp_get_max_threads()),
      p_(std::move(initial)),
      ff_(make_force_field(c, c.protocol.dt)),
      nl_(c.protocol.skin, threads_) {
  scratch_.threads = threads_;
  nl_.build(p_, ff_.planes);
}

void Engine::setup() { stats_ = compute_forces(p_, nl_, ff_, false, scratch_); }

void Engine::run(std::int64_t steps) {
  if (steps <= 0) return;
  if (threads_ == 1)
    run_serial(steps);
  else
    run_threaded(steps);
}

void Engine::run_serial(std::int64_t steps) {
  double overlap = 0;
  for (std::int64_t s = 0; s < steps; ++s) {
    initial_integrate(p_, dt_, 1);
    if (nl_.needs_rebuild(p_)) nl_.build(p_, ff_.planes);
    overlap = std::max(overlap, compute_forces(p_, nl_, ff_, true, scratch_).max_overlap);
    final_integrate(p_, dt_, 1);
    ++step_;
  }
  stats_.max_overlap = overlap;
}

void Engine::run_threaded(std::int64_t steps) {
  const int np = static_cast<int>(p_.size());
  const int nt = threads_;
  const std::size_t n6 = 6 * static_cast<std::size_t>(np);
  if (static_cast<int>(scratch_.buf.size()) != nt || scratch_.buf[0].size() != n6)
    scratch_.buf.assign(static_cast<std::size_t>(nt), std::vector<double>(n6));
  std::vector<int> moved(static_cast<std::size_t>(nt), 0);
  std::vector<double> overlap(static_cast<std::size_t>(nt), 0.0);
  const double trigger = 0.25 * nl_.skin() * nl_.skin();
  Particles& p = p_;

#pragma omp parallel num_threads(nt)
  {
    const int t = omp_get_thread_num();
    const int begin = static_cast<int>(static_cast<long>(np) * t / nt);
    const int end = static_cast<int>(static_cast<long>(np) * (t + 1) / nt);
    double* b = scratch_.buf[static_cast<std::size_t>(t)].data();
    for (std::int64_t s = 0; s < steps; ++s) {
      // Initial integrate (fix nve/sphere) of my block and the displacement check.
      int my_moved = 0;
      {
        const std::vector<double>& x0 = nl_.state_x0();
        const std::vector<double>& y0 = nl_.state_y0();
        const std::vector<double>& z0 = nl_.state_z0();
        for (int i = begin; i < end; ++i) {
          initial_integrate_particle(p, i, dt_);
          const double dx = p.x[i] - x0[i], dy = p.y[i] - y0[i], dz = p.z[i] - z0[i];
          if (!(dx * dx + dy * dy + dz * dz <= trigger)) my_moved = 1;
        }
      }
      moved[static_cast<std::size_t>(t)] = my_moved;
#pragma omp barrier
      bool rebuild = false;
      for (int u = 0; u < nt; ++u) rebuild = rebuild || moved[static_cast<std::size_t>(u)] != 0;
      if (rebuild) {
#pragma omp barrier
#pragma omp single
        nl_.build(p, ff_.planes);
      }
      // Pair forces of my block into my buffer.
      std::fill(b, b + n6, 0.0);
      overlap[static_cast<std::size_t>(t)] = std::max(
          overlap[static_cast<std::size_t>(t)],
          pair_forces(p, nl_.pairs(), ff_.pair, true, begin, end, b, b + np, b + 2 * np,
                      b + 3 * np, b + 4 * np, b + 5 * np));
#pragma omp barrier
      // Sum the buffers in thread order, add walls, gravity and load, and
      // finish the step for my block.
      for (int i = begin; i < end; ++i) {
        double f[6] = {0, 0, 0, 0, 0, 0};
        for (int u = 0; u < nt; ++u) {
          const double* q = scratch_.buf[static_cast<std::size_t>(u)].data();
          for (int c = 0; c < 6; ++c) f[c] += q[static_cast<std::size_t>(c) * np + i];
        }
        p.fx[i] = f[0];
        p.fy[i] = f[1];
        p.fz[i] = f[2];
        p.tx[i] = f[3];
        p.ty[i] = f[4];
        p.tz[i] = f[5];
        overlap[static_cast<std::size_t>(t)] =
            std::max(overlap[static_cast<std::size_t>(t)], body_forces(p, nl_, ff_, true, i));
        final_integrate_particle(p, i, dt_);
      }
      // No barrier here: the next initial integrate of my block needs only
      // my block's forces, and barrier one separates it from the pair loop.
    }
  }
  step_ += steps;
  stats_.max_overlap = *std::max_element(overlap.begin(), overlap.end());
}

Energies Engine::kinetic_energy() const {
  // Summed serially in index order: the same number for any thread count.
  Energies e;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    e.translational +=
        p_.mass[i] * (p_.vx[i] * p_.vx[i] + p_.vy[i] * p_.vy[i] + p_.vz[i] * p_.vz[i]);
    e.rotational += (p_.wx[i] * p_.wx[i] + p_.wy[i] * p_.wy[i] + p_.wz[i] * p_.wz[i]) *
                    p_.radius[i] * p_.radius[i] * p_.mass[i];
  }
  e.translational *= 0.5;
  e.rotational *= 0.5 * sphere_inertia_factor;
  return e;
}

double Engine::max_force() const {
  double m2 = 0;
  for (std::size_t i = 0; i < p_.size(); ++i)
    m2 = std::max(m2, p_.fx[i] * p_.fx[i] + p_.fy[i] * p_.fy[i] + p_.fz[i] * p_.fz[i]);
  return std::sqrt(m2);
}

Snapshot Engine::snapshot() const {
  Snapshot s;
  s.step = step_;
  s.time = static_cast<double>(step_) * dt_;
  const std::size_t n = p_.size();
  s.position.resize(n);
  s.velocity.resize(n);
  s.omega.resize(n);
  s.force.resize(n);
  s.torque.resize(n);
  s.radius = p_.radius;
  s.mass = p_.mass;
  for (std::size_t i = 0; i < n; ++i) {
    s.position[i] = {p_.x[i], p_.y[i], p_.z[i]};
    s.velocity[i] = {p_.vx[i], p_.vy[i], p_.vz[i]};
    s.omega[i] = {p_.wx[i], p_.wy[i], p_.wz[i]};
    s.force[i] = {p_.fx[i], p_.fy[i], p_.fz[i]};
    s.torque[i] = {p_.tx[i], p_.ty[i], p_.tz[i]};
  }
  const PairList& pl = nl_.pairs();
  for (std::size_t i = 0; i < n; ++i) {
    for (int e = pl.offset[i]; e < pl.offset[i + 1]; ++e) {
      const std::size_t j = static_cast<std::size_t>(pl.j[e]);
      const double dx = p_.x[i] - p_.x[j], dy = p_.y[i] - p_.y[j], dz = p_.z[i] - p_.z[j];
      const double radsum = p_.radius[i] + p_.radius[j];
      if (dx * dx + dy * dy + dz * dz >= radsum * radsum) continue;
      const law::Geometry g = law::make_geometry(dx, dy, dz);
      double sh[3] = {pl.shear[3 * e], pl.shear[3 * e + 1], pl.shear[3 * e + 2]};
      const law::Vec wr = law::rotation_rate(p_.radius[i], p_.wx[i], p_.wy[i], p_.wz[i],
                                             p_.radius[j], p_.wx[j], p_.wy[j], p_.wz[j], g);
      const law::Result r = law::evaluate(
          ff_.pair, g, radsum, law::effective_mass(p_.mass[i], p_.mass[j]), p_.vx[i] - p_.vx[j],
          p_.vy[i] - p_.vy[j], p_.vz[i] - p_.vz[j], wr.x, wr.y, wr.z, sh, false);
      PairContact c;
      c.i = static_cast<std::int32_t>(i);
      c.j = static_cast<std::int32_t>(j);
      c.force = {r.fx, r.fy, r.fz};
      c.branch = {dx, dy, dz};
      // Middle of the overlap, on the line of centres.
      const double from_i = p_.radius[i] - 0.5 * (radsum - g.r);
      c.point = {p_.x[i] - dx * g.rinv * from_i, p_.y[i] - dy * g.rinv * from_i,
                 p_.z[i] - dz * g.rinv * from_i};
      c.sliding = r.sliding;
      s.contacts.push_back(c);
    }
  }
  for (int w = 0; w < wall_count; ++w) {
    const WallList& wl = nl_.walls()[w];
    for (int i : wl.near) {
      const auto d = wall_offset(ff_.planes[w], p_.x[i], p_.y[i], p_.z[i]);
      const double rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
      if (rsq > p_.radius[i] * p_.radius[i]) continue;
      const law::Geometry g = law::make_geometry(d[0], d[1], d[2]);
      double sh[3] = {wl.shear[3 * i], wl.shear[3 * i + 1], wl.shear[3 * i + 2]};
      const law::Vec wr = law::rotation_rate_wall(p_.radius[i], p_.wx[i], p_.wy[i], p_.wz[i], g);
      const law::Result r = law::evaluate(ff_.wall[w], g, p_.radius[i], p_.mass[i], p_.vx[i],
                                          p_.vy[i], p_.vz[i], wr.x, wr.y, wr.z, sh, false);
      WallContact c;
      c.i = i;
      c.wall = w;
      c.force = {r.fx, r.fy, r.fz};
      c.branch = {d[0], d[1], d[2]};
      c.point = {p_.x[i] - d[0], p_.y[i] - d[1], p_.z[i] - d[2]};
      c.sliding = r.sliding;
      s.wall_contacts.push_back(c);
    }
  }
  return s;
}

}  // namespace cvd::dem
