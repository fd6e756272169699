#include "dem/engine.hpp"

#include <algorithm>
#include <cmath>
#include <omp.h>

#include "dem/integrator.hpp"

namespace cvd::dem {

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

void Engine::step() {
  initial_integrate(p_, dt_, threads_);
  if (nl_.needs_rebuild(p_)) nl_.build(p_, ff_.planes);
  stats_ = compute_forces(p_, nl_, ff_, true, scratch_);
  final_integrate(p_, dt_, threads_);
  ++step_;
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
