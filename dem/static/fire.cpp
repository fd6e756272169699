#include "dem/static/fire.hpp"

#include <fmt/format.h>

#include <chrono>
#include <algorithm>
#include <cmath>

namespace cvd::dem {

FireResult fire_relax(Engine& e, const FireOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  Particles& p = e.particles();
  const std::size_t n = p.size();
  const double d = 2 * p.radius.front();
  FireResult out;
  double alpha = o.alpha_start;
  int positive = 0;
  e.setup();
  auto residual = [&] {
    double f = 0, t = 0;
    for (std::size_t i = 0; i < n; ++i) {
      f = std::max(f, p.fx[i] * p.fx[i] + p.fy[i] * p.fy[i] + p.fz[i] * p.fz[i]);
      t = std::max(t, p.tx[i] * p.tx[i] + p.ty[i] * p.ty[i] + p.tz[i] * p.tz[i]);
    }
    out.max_force = std::sqrt(f);
    out.max_torque = std::sqrt(t);
    return out.max_force < o.force_tol && out.max_torque < o.force_tol * d;
  };
  while (!residual()) {
    if (out.steps >= o.max_steps) {
      out.reason = fmt::format("FIRE not at rest after {} steps (largest net force {:.3g} mg)", out.steps,
                               out.max_force);
      break;
    }
    for (int k = 0; k < o.check_every; ++k) {
      e.run(1);
      ++out.steps;
      double pv = 0, vv = 0, ff = 0, pw = 0, ww = 0, tt = 0;
      for (std::size_t i = 0; i < n; ++i) {
        pv += p.fx[i] * p.vx[i] + p.fy[i] * p.vy[i] + p.fz[i] * p.vz[i];
        vv += p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i];
        ff += p.fx[i] * p.fx[i] + p.fy[i] * p.fy[i] + p.fz[i] * p.fz[i];
        pw += p.tx[i] * p.wx[i] + p.ty[i] * p.wy[i] + p.tz[i] * p.wz[i];
        ww += p.wx[i] * p.wx[i] + p.wy[i] * p.wy[i] + p.wz[i] * p.wz[i];
        tt += p.tx[i] * p.tx[i] + p.ty[i] * p.ty[i] + p.tz[i] * p.tz[i];
      }
      if (!std::isfinite(vv + ww)) {
        out.reason = "FIRE diverged (non-finite velocities)";
        break;
      }
      if (pv + pw > 0) {
        const double cv = ff > 0 ? alpha * std::sqrt(vv / ff) : 0;
        const double cw = tt > 0 ? alpha * std::sqrt(ww / tt) : 0;
        for (std::size_t i = 0; i < n; ++i) {
          p.vx[i] = (1 - alpha) * p.vx[i] + cv * p.fx[i];
          p.vy[i] = (1 - alpha) * p.vy[i] + cv * p.fy[i];
          p.vz[i] = (1 - alpha) * p.vz[i] + cv * p.fz[i];
          p.wx[i] = (1 - alpha) * p.wx[i] + cw * p.tx[i];
          p.wy[i] = (1 - alpha) * p.wy[i] + cw * p.ty[i];
          p.wz[i] = (1 - alpha) * p.wz[i] + cw * p.tz[i];
        }
        if (++positive > o.n_min) alpha *= o.f_alpha;
      } else {
        for (auto* v : {&p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz}) std::fill(v->begin(), v->end(), 0.0);
        alpha = o.alpha_start;
        positive = 0;
        ++out.restarts;
      }
    }
    if (!out.reason.empty()) break;
  }
  out.converged = out.reason.empty();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

FireResult fire_relax_scaled(Engine& e, const DemConfig& c, double dt_factor, const FireOptions& o) {
  DemConfig fast = c;
  fast.protocol.dt = c.protocol.dt * dt_factor;
  Engine f(fast, e.particles(), e.requested_threads());
  f.neighbours().restore(e.neighbours().state());
  const FireResult r = fire_relax(f, o);
  e.particles() = f.particles();
  Particles& p = e.particles();
  for (auto* v : {&p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz}) std::fill(v->begin(), v->end(), 0.0);
  e.neighbours().restore(f.neighbours().state());
  return r;
}

}  // namespace cvd::dem
