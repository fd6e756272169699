#include "dem/static/minimiser.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "dem/contact_law.hpp"
#include "dem/forces.hpp"
#include "dem/static/network_solver.hpp"

namespace cvd::dem {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct Residual {
  double max_force = 0, max_torque = 0, norm = 0;  // norm: L2 of (f, t/d) over all particles
};

// Forces of the current state at rest (no damping: velocities are zero).
Residual evaluate(Engine& e, const ForceField& ff, ForceScratch& scratch, double d) {
  Particles& p = e.particles();
  compute_forces(p, e.neighbours(), ff, false, scratch);
  Residual r;
  double sum = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double f2 = p.fx[i] * p.fx[i] + p.fy[i] * p.fy[i] + p.fz[i] * p.fz[i];
    const double t2 = p.tx[i] * p.tx[i] + p.ty[i] * p.ty[i] + p.tz[i] * p.tz[i];
    r.max_force = std::max(r.max_force, std::sqrt(f2));
    r.max_torque = std::max(r.max_torque, std::sqrt(t2));
    sum += f2 + t2 / (d * d);
  }
  r.norm = std::sqrt(sum);
  return r;
}

// Contact status in the active set: 0 out (open), 1 sticking, 2 sliding.
// One entry per pair-list entry, then one per (wall, particle).
struct ActiveSet {
  std::vector<char> pair, wall;  // wall: wall_count * n
};

// The standing state of a contact of branch d (centre j or wall point to i)
// with history s; returns status and fills the linearised state.
char contact_state(const Vec3& d, double radsum, double ri, double rj, const law::Params& lp,
                   const double* s, double gap_tol, bool wall, stiffness::ContactState& c) {
  const double r = std::sqrt(stiffness::dot(d, d));
  const double overlap = radsum - r;
  if (overlap <= -gap_tol) return 0;
  c.n = stiffness::scale(1.0 / r, d);
  c.r = r;
  c.f_normal = std::max(0.0, lp.kn * overlap);
  c.f_tangential = {-lp.kt * s[0], -lp.kt * s[1], -lp.kt * s[2]};
  c.ri = ri;
  c.rj = rj;
  c.kn = lp.kn;
  c.wall = wall;
  const double ft = std::sqrt(stiffness::dot(c.f_tangential, c.f_tangential));
  const bool sliding = ft > 0 && ft >= lp.mu * c.f_normal * (1 - 1e-9);
  c.kt = lp.mu > 0 ? lp.kt : 0.0;
  if (sliding) c.slip = stiffness::scale(-1.0 / ft, c.f_tangential);
  return sliding ? 2 : 1;
}

Vec3 pair_branch(const Particles& p, int i, int j) {
  return {p.x[i] - p.x[j], p.y[i] - p.y[j], p.z[i] - p.z[j]};
}

Vec3 wall_branch(const Particles& p, const WallPlane& w, int i) {
  const auto d = wall_offset(w, p.x[i], p.y[i], p.z[i]);
  return {d[0], d[1], d[2]};
}

// The active set and the linearised contacts of the current state.
ActiveSet gather(Engine& e, double gap_tol, std::vector<NetworkContact>& out) {
  const Particles& p = e.particles();
  NeighbourList& nl = e.neighbours();
  const ForceField& ff = e.force_field();
  const int n = static_cast<int>(p.size());
  ActiveSet a;
  out.clear();
  const PairList& pl = nl.pairs();
  a.pair.assign(pl.pairs(), 0);
  for (int i = 0; i < n; ++i)
    for (int k = pl.offset[i]; k < pl.offset[i + 1]; ++k) {
      const int j = pl.j[k];
      NetworkContact nc;
      a.pair[k] = contact_state(pair_branch(p, i, j), p.radius[i] + p.radius[j], p.radius[i],
                                p.radius[j], ff.pair, &pl.shear[3 * k], gap_tol, false, nc.state);
      if (!a.pair[k]) continue;
      nc.i = i;
      nc.j = j;
      out.push_back(nc);
    }
  a.wall.assign(static_cast<std::size_t>(wall_count) * n, 0);
  for (int w = 0; w < wall_count; ++w)
    for (int i : nl.walls()[w].near) {
      NetworkContact nc;
      char& st = a.wall[static_cast<std::size_t>(w) * n + i];
      st = contact_state(wall_branch(p, ff.planes[w], i), p.radius[i], p.radius[i], 0.0,
                         ff.wall[w], &nl.walls()[w].shear[3 * i], gap_tol, true, nc.state);
      if (!st) continue;
      nc.i = i;
      nc.j = -1;
      out.push_back(nc);
    }
  return a;
}

struct SavedState {
  std::vector<double> x, y, z;
  NeighbourList::State nl;
};

SavedState save(Engine& e) {
  const Particles& p = e.particles();
  return {p.x, p.y, p.z, e.neighbours().state()};
}

void restore(Engine& e, const SavedState& s) {
  Particles& p = e.particles();
  p.x = s.x;
  p.y = s.y;
  p.z = s.z;
  e.neighbours().restore(s.nl);
}

// History update of a contact that was closed before the step: s += ds,
// then projected onto the new tangent plane (law::advance_history with v_t dt = ds).
void advance(double* s, const Vec3& d, const Vec3& du, const Vec3& spin) {
  const law::Geometry g = law::make_geometry(d[0], d[1], d[2]);
  const Vec3 n = stiffness::scale(g.rinv, d);
  const Vec3 ds = stiffness::sub(stiffness::project(n, du), stiffness::cross(spin, n));
  law::advance_history(s, {ds[0], ds[1], ds[2]}, 1.0, g, true);
}

// Moves the state by alpha * u (6 per particle) and advances the histories of
// the contacts closed before the move (their status in `before`).
void apply_step(Engine& e, const std::vector<double>& u, double alpha, const ActiveSet& before) {
  Particles& p = e.particles();
  NeighbourList& nl = e.neighbours();
  const ForceField& ff = e.force_field();
  const int n = static_cast<int>(p.size());
  for (int i = 0; i < n; ++i) {
    p.x[i] += alpha * u[6 * i];
    p.y[i] += alpha * u[6 * i + 1];
    p.z[i] += alpha * u[6 * i + 2];
  }
  auto du_of = [&](int i) { return Vec3{alpha * u[6 * i], alpha * u[6 * i + 1], alpha * u[6 * i + 2]}; };
  auto dth_of = [&](int i) { return Vec3{alpha * u[6 * i + 3], alpha * u[6 * i + 4], alpha * u[6 * i + 5]}; };
  PairList& pl = nl.pairs();
  const bool rebuild = nl.needs_rebuild(p);
  for (int i = 0; i < n; ++i)
    for (int k = pl.offset[i]; k < pl.offset[i + 1]; ++k) {
      if (before.pair[k] == 0) continue;
      const int j = pl.j[k];
      double* s = &pl.shear[3 * k];
      const Vec3 spin = stiffness::add(stiffness::scale(p.radius[i], dth_of(i)),
                                     stiffness::scale(p.radius[j], dth_of(j)));
      advance(s, pair_branch(p, i, j), stiffness::sub(du_of(i), du_of(j)), spin);
    }
  for (int w = 0; w < wall_count; ++w)
    for (int i : nl.walls()[w].near) {
      if (before.wall[static_cast<std::size_t>(w) * n + i] == 0) continue;
      double* s = &nl.walls()[w].shear[3 * i];
      advance(s, wall_branch(p, ff.planes[w], i), du_of(i), stiffness::scale(p.radius[i], dth_of(i)));
    }
  // Lists follow the particles; histories are carried over (never needed at
  // the small strains of a settle, kept for large loads).
  if (rebuild) nl.build(p, ff.planes);
}

}  // namespace

std::pair<double, double> static_residual(Engine& e) {
  ForceScratch scratch;
  const Residual r = evaluate(e, e.force_field(), scratch, 2 * e.particles().radius.front());
  return {r.max_force, r.max_torque};
}

namespace {

// Newton's iteration at one load level (gravity and load of `ff` and p.fext_z).
// Long: Newton's loop with its refactorisation check, trust region and backtracking, whose state (residual, solver, last ratio) lives across the iterations.
void newton(Engine& e, const ForceField& ff, const MinimiserOptions& o, double d, MinimiserResult& out) {
  Particles& p = e.particles();
  const long n = static_cast<long>(p.size());
  ForceScratch scratch;
  Residual res = evaluate(e, ff, scratch, d);
  std::unique_ptr<NetworkSolver> solver;
  ActiveSet factor_set;
  double last_ratio = 1;
  std::vector<NetworkContact> contacts;
  auto converged = [&] { return res.max_force < o.force_tol && res.max_torque < o.force_tol * d; };
  int iterations = 0;
  while (!converged()) {
    if (iterations == o.max_iterations) {
      out.reason = fmt::format("not in equilibrium after {} Newton iterations (largest net force {:.3g} mg, "
                               "tolerance {:.3g})", iterations, res.max_force, o.force_tol);
      break;
    }
    const ActiveSet set = gather(e, o.gap_tolerance, contacts);
    if (solver) {
      for (std::size_t k = 0; k < set.pair.size() && k < factor_set.pair.size(); ++k) {
        if (factor_set.pair[k] && !set.pair[k]) ++out.opened;
        if (!factor_set.pair[k] && set.pair[k]) ++out.closed;
      }
    }
    const bool changed = !solver || set.pair != factor_set.pair || set.wall != factor_set.wall;
    if (changed || last_ratio > o.refactor_ratio) {
      const auto tf = Clock::now();
      try {
        solver = std::make_unique<NetworkSolver>(n, contacts);
      } catch (const std::runtime_error& err) {
        out.reason = err.what();
        break;
      }
      out.factorise_seconds += seconds_since(tf);
      ++out.factorisations;
      out.unknowns = solver->dofs();
      factor_set = set;
    }
    std::vector<double> b(6 * n);
    for (long i = 0; i < n && out.reason.empty(); ++i) {
      b[6 * i] = p.fx[i], b[6 * i + 1] = p.fy[i], b[6 * i + 2] = p.fz[i];
      b[6 * i + 3] = p.tx[i], b[6 * i + 4] = p.ty[i], b[6 * i + 5] = p.tz[i];
      for (int k = 0; k < 6; ++k)
        if (!solver->has_dof(i, k) && std::fabs(b[6 * i + k]) > o.force_tol * (k < 3 ? 1 : d)) {
          out.reason = fmt::format("particle {} has a net {} of {:.3g} and nothing to hold it "
                                   "(no contact{})", i, k < 3 ? "force" : "torque",
                                   std::fabs(b[6 * i + k]), k < 3 ? "" : " with tangential stiffness");
          break;
        }
    }
    if (!out.reason.empty()) break;
    NetworkSolver::Solution step;
    try {
      step = solver->solve(b, 1e-12, 1);
    } catch (const std::runtime_error& err) {
      out.reason = err.what();
      break;
    }
    // Trust region: no particle moves more than max_step in one iteration.
    double largest = 0;
    for (long i = 0; i < n; ++i)
      largest = std::max(largest, std::sqrt(step.u[6 * i] * step.u[6 * i] + step.u[6 * i + 1] * step.u[6 * i + 1] +
                                            step.u[6 * i + 2] * step.u[6 * i + 2]));
    double alpha = largest > o.max_step ? o.max_step / largest : 1.0;
    // Backtracking on the residual norm.
    const SavedState before = save(e);
    Residual next;
    for (int tries = 0;; ++tries) {
      apply_step(e, step.u, alpha, set);
      next = evaluate(e, ff, scratch, d);
      if (next.norm < res.norm || tries == 8) break;
      restore(e, before);
      alpha *= 0.5;
      ++out.halvings;
    }
    last_ratio = res.norm > 0 ? next.norm / res.norm : 0;
    if (alpha < 1) last_ratio = 1;  // the factor is stale: refactorise
    res = next;
    ++iterations;
    ++out.iterations;
    out.history.push_back(res.max_force);
    if (!std::isfinite(res.norm)) {
      out.reason = "the Newton iteration diverged (non-finite forces)";
      break;
    }
  }
  out.max_force = res.max_force;
  out.max_torque = res.max_torque;
  out.converged = out.reason.empty() && converged();
}

}  // namespace

MinimiserResult minimise(Engine& e, const MinimiserOptions& o) {
  const auto t0 = Clock::now();
  Particles& p = e.particles();
  for (auto* v : {&p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz}) std::fill(v->begin(), v->end(), 0.0);
  const double d = 2 * p.radius.front();
  MinimiserResult out;
  {
    ForceScratch scratch;
    out.initial_max_force = evaluate(e, e.force_field(), scratch, d).max_force;
  }
  // Load stepping: gravity from gravity_start to full and the load from 0 to
  // full in `load_steps` equal increments, each solved to the tolerance, so
  // that the histories follow a quasi-static path and each Newton start is
  // close to its answer.
  const std::vector<double> fext = p.fext_z;
  ForceField ff = e.force_field();
  const double g = ff.gravity;
  const int steps = std::max(1, o.load_steps);
  for (int k = 1; k <= steps; ++k) {
    const double lambda = static_cast<double>(k) / steps;
    ff.gravity = g * (o.gravity_start + lambda * (1 - o.gravity_start));
    for (std::size_t i = 0; i < p.size(); ++i) p.fext_z[i] = lambda * fext[i];
    newton(e, ff, o, d, out);
    if (!out.converged) {
      out.reason = fmt::format("load step {} of {}: {}", k, steps, out.reason);
      break;
    }
  }
  p.fext_z = fext;
  std::vector<NetworkContact> contacts;
  // The final closed set, as the DEM sees it (overlap > 0).
  const ActiveSet final_set = gather(e, 0.0, contacts);
  for (char st : final_set.pair) out.pair_contacts += st != 0, out.sliding += st == 2;
  for (char st : final_set.wall) out.wall_contacts += st != 0, out.sliding += st == 2;
  out.seconds = seconds_since(t0);
  return out;
}

}  // namespace cvd::dem
