#include "dem/static/linear_response.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <functional>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "dem/static/contact_stiffness.hpp"
#include "dem/static/near_contacts.hpp"
#include "dem/static/network_solver.hpp"

namespace cvd::dem {
namespace {

using stiffness::add;
using stiffness::ContactState;
using stiffness::cross;
using stiffness::dot;
using stiffness::project;
using stiffness::scale;
using stiffness::sub;

double norm(const Vec3& v) { return std::sqrt(dot(v, v)); }
Vec3 unit(const Vec3& v) { return scale(1.0 / norm(v), v); }
const Vec3 zero{0, 0, 0};

enum class Status : char { stuck, sliding, open };

// One contact along the load path: a contact of the settled snapshot or a
// near contact that may close. Geometry and forces are those at the start
// of the current increment; `working` and what follows it are the active
// set's trial for the increment.
struct Tracked {
  long i = 0, j = -1;  // j = -1: a wall
  int wall = -1;
  long source = -1;    // index in the snapshot's list; -1: a near contact
  double ri = 0, rj = 0, kn = 0, kt = 0, mu = 0;  // kt = 0: frictionless
  Vec3 branch{};       // pair: x_i - x_j; wall: from the plane to the centre
  double overlap = 0;  // [d]; negative: a gap
  Vec3 f_tangential{}; // tangential force on i (its history), 0 when open
  Status status = Status::open;
  Vec3 force_dir{};    // sliding: unit direction of the tangential force
  double cap_fn = 0;   // sliding: the normal force its cap mu F_n uses (lagged one solve)
  Vec3 settled_force{};  // in the settled snapshot (0 for a near contact)

  Status working = Status::open;
  double closure = 1;  // closing from open: fraction of the increment after it closed
  int toggles = 0;
  bool frozen = false;  // cycled: held at its start status for the rest of the increment

  Vec3 n() const { return unit(branch); }
  bool closed_at_start() const { return status != Status::open; }
  bool closing() const { return working != Status::open && !closed_at_start(); }
  // Its force on i in the equilibrium at the start of the increment.
  Vec3 standing() const { return closed_at_start() ? add(scale(kn * overlap, n()), f_tangential) : zero; }
  // Tangential stiffness over the increment: a contact that closes during
  // it carries k_t over the part after its closure only.
  double working_kt() const { return kt * (closing() ? closure : 1.0); }

  // The linearised law of the working status (contact_stiffness.hpp).
  ContactState state(bool sliding_tangent) const {
    ContactState c;
    c.n = n();
    c.r = norm(branch);
    c.f_normal = std::max(0.0, kn * overlap);
    c.f_tangential = f_tangential;
    c.ri = ri;
    c.rj = rj;
    c.kn = kn;
    c.kt = mu > 0 ? working_kt() : 0.0;
    c.wall = j < 0;
    if (working == Status::sliding) {
      if (sliding_tangent) c.slip = scale(-1.0, force_dir);
      else c.kt = 0;
    }
    return c;
  }
  // The sliding cap's pull along its direction: mu F_n minus what the
  // history already carries there.
  Vec3 cap_correction(bool sliding_tangent) const {
    if (working != Status::sliding) return zero;
    // (Without its tangent the whole cap: mu F_n along the last trial.)
    return sub(scale(mu * cap_fn, force_dir), sliding_tangent ? scale(dot(f_tangential, force_dir), force_dir) : f_tangential);
  }
};

// Adds a force dft on i (and -dft on j) applied at the contact point, with
// its torques (torque_i = -R_i n x F_t, docs/model.md §3).
void add_at_contact(std::vector<double>& b, const Tracked& t, const Vec3& n, const Vec3& dft) {
  const Vec3 lever = cross(n, dft);
  for (int a = 0; a < 3; ++a) {
    b[6 * t.i + a] += dft[a];
    b[6 * t.i + 3 + a] -= t.ri * lever[a];
    if (t.j >= 0) {
      b[6 * t.j + a] -= dft[a];
      b[6 * t.j + 3 + a] -= t.rj * lever[a];
    }
  }
}

// The translations and rotations of a contact's two bodies in the solution
// `u` (6 per particle); zero for the wall's side.
struct BodyIncrements {
  Vec3 du_i, dth_i, du_j = zero, dth_j = zero;
};

BodyIncrements body_increments(const Tracked& t, const std::vector<double>& u) {
  BodyIncrements b;
  for (int a = 0; a < 3; ++a) {
    b.du_i[a] = u[6 * t.i + a];
    b.dth_i[a] = u[6 * t.i + 3 + a];
    if (t.j >= 0) {
      b.du_j[a] = u[6 * t.j + a];
      b.dth_j[a] = u[6 * t.j + 3 + a];
    }
  }
  return b;
}

struct Motion {
  Vec3 du_rel, ds;  // relative translation (i - j), tangential displacement
  double approach;
};

Motion motion(const Tracked& t, const std::vector<double>& u) {
  const BodyIncrements b = body_increments(t, u);
  const Vec3 n = t.n();
  Motion m;
  m.du_rel = sub(b.du_i, b.du_j);
  m.approach = dot(n, m.du_rel);
  const Vec3 spin = add(scale(t.ri, b.dth_i), scale(t.rj, b.dth_j));
  m.ds = sub(project(n, m.du_rel), cross(spin, n));
  return m;
}

// The elastic trial tangential force after the motion m: the history plus
// the working tangential spring.
Vec3 trial_force(const Tracked& t, const Motion& m) { return sub(t.f_tangential, scale(t.working_kt(), m.ds)); }

class ActiveSet {
 public:
  ActiveSet(long n, std::vector<Tracked> tracked, const LinearOptions& options, double total_load,
            LinearResponse& out)
      : n_(n), tracked_(std::move(tracked)), options_(options), tol_(options.relative_force_tol * total_load),
        out_(out) {}

  std::vector<Tracked>& tracked() { return tracked_; }

  // Solves one load increment from the current state; on success the state
  // moves to its end and `u` holds the increment. False: it did not settle
  // within max_rounds (the state is unchanged).
  bool increment(const std::vector<Vec3>& load, std::vector<double>& u) {
    for (auto& t : tracked_) {
      t.working = t.status;
      t.closure = 1;
      t.toggles = 0;
      t.frozen = false;
      t.cap_fn = t.status == Status::sliding ? t.kn * t.overlap : 0.0;
    }
    solver_.reset();
    for (int round = 0; round < options_.max_rounds; ++round) {
      if (out_.active_set_rounds >= options_.max_solves) return false;
      u = solve(load);
      if (!options_.active_set) break;
      bool again = update(u);
      // Near contacts join open: they change nothing until one closes.
      if (!again && before_accept && before_accept(u)) again = update(u);
      if (!again) {
        accept(u);
        return true;
      }
    }
    if (!options_.active_set) {
      accept(u);
      return true;
    }
    return false;
  }

  // Called when an increment has settled, before it is taken: true asks for
  // another round (e.g. near contacts were added).
  std::function<bool(const std::vector<double>&)> before_accept;

  void watch(Tracked t) {
    t.working = t.status;
    tracked_.push_back(t);
  }

 private:
  std::vector<double> solve(const std::vector<Vec3>& load) {
    std::vector<NetworkContact> network;
    std::vector<double> b(6 * n_, 0.0);
    for (long p = 0; p < n_; ++p)
      for (int a = 0; a < 3; ++a) b[6 * p + a] = load[p][a];
    for (const auto& t : tracked_) {
      // K u = load + (the linear law's force at u = 0) - (the standing force).
      const Vec3 n = t.n();
      const double fn_now = t.working != Status::open ? t.kn * t.overlap : 0.0;
      const double fn_was = t.closed_at_start() ? t.kn * t.overlap : 0.0;
      for (int a = 0; a < 3; ++a) {
        b[6 * t.i + a] += (fn_now - fn_was) * n[a];
        if (t.j >= 0) b[6 * t.j + a] -= (fn_now - fn_was) * n[a];
      }
      if (t.working == Status::open) {
        if (t.closed_at_start()) add_at_contact(b, t, n, scale(-1.0, t.f_tangential));
        continue;
      }
      add_at_contact(b, t, n, t.cap_correction(options_.sliding_tangent));
      network.push_back({t.state(options_.sliding_tangent), t.i, t.j});
    }
    if (!solver_) {
      solver_ = std::make_unique<NetworkSolver>(n_, network);
      ++out_.factorisations;
    }
    out_.dofs = solver_->dofs();
    out_.rattlers = solver_->rattlers();
    out_.factorisation = solver_->factorisation();
    // (A torque on a particle without rotational stiffness is dropped.)
    for (long p = 0; p < n_; ++p)
      for (int a = 0; a < 3; ++a)
        if (std::abs(b[6 * p + a]) > 0 && !solver_->has_dof(p, a))
          throw std::runtime_error(fmt::format("particle {} is loaded and has no contacts", p));
    const auto sol = solver_->solve(b, 1e-12, 50);
    ++out_.active_set_rounds;
    out_.corrections = sol.corrections;
    out_.residual = std::max(out_.residual, sol.residual);
    return sol.u;
  }

  // The active-set step after a solve: status changes for the worst
  // violators (tension, penetration, beyond or back inside the cone) and
  // the lagged sliding caps and closure fractions. True: solve again.
  // Long: the status changes, the lagged caps and the re-entry guard work on one list of violations and must be applied together.
  bool update(const std::vector<double>& u) {
    struct Violation {
      std::size_t k;
      double size;
      Status to;
    };
    std::vector<Violation> violations;
    bool again = false;
    for (std::size_t k = 0; k < tracked_.size(); ++k) {
      Tracked& t = tracked_[k];
      if (t.frozen) continue;
      const Motion m = motion(t, u);
      const double overlap = t.overlap - m.approach;
      if (t.working == Status::open) {
        if (overlap * t.kn > tol_) violations.push_back({k, overlap * t.kn, Status::stuck});
        continue;
      }
      if (overlap * t.kn < -tol_) {
        violations.push_back({k, -overlap * t.kn, Status::open});
        continue;
      }
      if (t.closing() && m.approach > 0 && options_.closing_tangent == ClosingTangent::after_closure) {
        const double closure = std::clamp(overlap / m.approach, 0.0, 1.0);
        if (std::abs(closure - t.closure) * t.kt * norm(m.ds) > tol_) {
          t.closure = closure;
          solver_.reset();
          again = true;
        }
      }
      if (t.mu <= 0) continue;
      const double cap = t.mu * t.kn * std::max(overlap, 0.0);
      const Vec3 trial = trial_force(t, m);
      const double size = norm(trial);
      if (t.working == Status::stuck) {
        if (size - cap > tol_) violations.push_back({k, size - cap, Status::sliding});
        continue;
      }
      if (cap - size > tol_) {
        violations.push_back({k, cap - size, Status::stuck});
        continue;
      }
      // Sliding on: its cap follows F_n (lagged) and its direction the trial.
      if (std::abs(t.mu * t.kn * overlap - t.mu * t.cap_fn) > tol_) {
        t.cap_fn = t.kn * overlap;
        again = true;
      }
      if (size > 0 && norm(sub(unit(trial), t.force_dir)) * cap > tol_) {
        t.force_dir = unit(trial);
        if (options_.sliding_tangent) solver_.reset();
        again = true;
      }
    }
    if (violations.empty()) return again;
    double worst = 0;
    for (const auto& v : violations) worst = std::max(worst, v.size);
    bool changed = false;
    for (const auto& v : violations) {
      Tracked& t = tracked_[v.k];
      if (v.size < options_.worst_fraction * worst) continue;
      changed = true;
      if (t.toggles >= 2) {
        // No re-entry cycling: a contact that would change a third time
        // keeps the status it had at the start of the increment, for the
        // rest of it (measured: near contacts of a particle the opened weak
        // contacts leave nearly free, 4 x 4 x 8 box at 0.1 mg).
        t.working = t.status;
        t.frozen = true;
        continue;
      }
      const Motion m = motion(t, u);
      ++t.toggles;
      t.working = v.to;
      if (v.to == Status::sliding) {
        t.force_dir = unit(trial_force(t, m));
        t.cap_fn = t.kn * (t.overlap - m.approach);
      } else if (v.to == Status::stuck && t.closing()) {
        t.closure = m.approach > 0 ? std::clamp((t.overlap - m.approach) / m.approach, 0.0, 1.0) : 1.0;
        if (options_.closing_tangent == ClosingTangent::none) t.closure = 0;
      }
    }
    if (!changed) return again;
    solver_.reset();
    return true;
  }

  // Moves the state to the end of the increment.
  void accept(const std::vector<double>& u) {
    for (auto& t : tracked_) {
      out_.frozen += t.frozen;
      const Motion m = motion(t, u);
      const Vec3 n = t.n();
      Vec3 force = zero;
      if (t.working != Status::open) {
        const BodyIncrements b = body_increments(t, u);
        const auto inc = stiffness::increment(t.state(options_.sliding_tangent), b.du_i, b.dth_i, b.du_j, b.dth_j);
        force = add(add(add(scale(t.kn * t.overlap, n), t.f_tangential), inc.force_i), t.cap_correction(options_.sliding_tangent));
      }
      t.branch = t.j >= 0 ? add(t.branch, m.du_rel) : add(t.branch, scale(m.approach, n));
      t.overlap -= m.approach;
      t.status = t.working;
      if (t.status == Status::open) {
        t.f_tangential = zero;
        continue;
      }
      t.f_tangential = t.mu > 0 ? project(t.n(), force) : zero;
      if (t.status == Status::sliding) {
        const double cap = t.mu * t.kn * t.overlap, size = norm(t.f_tangential);
        if (size > 0) {
          t.force_dir = unit(t.f_tangential);
          t.f_tangential = scale(cap, t.force_dir);
        }
      }
    }
  }

  long n_;
  std::vector<Tracked> tracked_;
  LinearOptions options_;
  double tol_;
  LinearResponse& out_;
  std::unique_ptr<NetworkSolver> solver_;
};

Tracked settled_contact(long source, long i, long j, int wall, const Vec3& force, const Vec3& branch, double ri,
                        double rj, const ContactParameters& law, bool sliding) {
  Tracked t;
  t.i = i;
  t.j = j;
  t.wall = wall;
  t.source = source;
  t.ri = ri;
  t.rj = rj;
  t.kn = law.kn;
  t.kt = law.mu > 0 ? law.kt : 0.0;
  t.mu = law.mu;
  t.branch = branch;
  const Vec3 n = unit(branch);
  t.overlap = dot(force, n) / law.kn;
  t.f_tangential = law.mu > 0 ? project(n, force) : zero;
  t.status = Status::stuck;
  if (sliding && law.mu > 0 && norm(t.f_tangential) > 0) {
    t.status = Status::sliding;
    t.force_dir = unit(t.f_tangential);
  }
  t.settled_force = force;
  return t;
}

// The settled network: every contact of the snapshot, pairs then walls, in
// the snapshot's order, with its standing force and status.
std::vector<Tracked> settled_network(const Snapshot& s, const DemConfig& config) {
  std::vector<Tracked> tracked;
  for (std::size_t k = 0; k < s.contacts.size(); ++k) {
    const auto& c = s.contacts[k];
    tracked.push_back(settled_contact(static_cast<long>(k), c.i, c.j, -1, c.force, c.branch, s.radius[c.i],
                                      s.radius[c.j], config.contact, c.sliding));
  }
  for (std::size_t k = 0; k < s.wall_contacts.size(); ++k) {
    const auto& c = s.wall_contacts[k];
    tracked.push_back(settled_contact(static_cast<long>(k), c.i, -1, c.wall, c.force, c.branch, s.radius[c.i], 0.0,
                                      config.wall[c.wall], c.sliding));
  }
  return tracked;
}

// The open gaps up to `max_gap` (near_contacts), as contacts to watch: open,
// with the law of their pair or wall; pairs then walls.
std::vector<Tracked> near_network(const Snapshot& s, const DemConfig& config, double max_gap) {
  const NearContacts near = near_contacts(s, config, max_gap);
  std::vector<Tracked> out;
  for (const auto& c : near.pairs) {
    Tracked t;
    t.i = c.i;
    t.j = c.j;
    t.ri = s.radius[c.i];
    t.rj = s.radius[c.j];
    t.kn = config.contact.kn;
    t.mu = config.contact.mu;
    t.kt = t.mu > 0 ? config.contact.kt : 0.0;
    t.branch = sub(s.position[c.i], s.position[c.j]);
    t.overlap = -c.gap;
    out.push_back(t);
  }
  for (const auto& c : near.walls) {
    Tracked t;
    t.i = c.i;
    t.wall = c.wall;
    t.ri = s.radius[c.i];
    const auto& law = config.wall[c.wall];
    t.kn = law.kn;
    t.mu = law.mu;
    t.kt = t.mu > 0 ? law.kt : 0.0;
    t.branch = c.branch;
    t.overlap = -c.gap;
    out.push_back(t);
  }
  return out;
}

// The response's contacts: each closed one (and each settled one that
// opened, with the force it lost) as the change of its force, the
// snapshot's contacts first in their order (tracked holds them so); the
// counts of those that opened, closed and slid.
void record_contacts(const std::vector<Tracked>& tracked, const Snapshot& s, LinearResponse& out) {
  for (const Tracked& t : tracked) {
    const bool closed = t.status != Status::open;
    const Vec3 force = closed ? add(scale(t.kn * t.overlap, t.n()), t.f_tangential) : zero;
    if (t.source < 0 && !closed) continue;
    if (t.source >= 0 && !closed) ++out.opened;
    if (t.source < 0) ++out.closed;
    if (t.status == Status::sliding && t.source >= 0) ++out.slid;
    const Vec3 df = sub(force, t.settled_force);
    if (t.j >= 0) {
      PairContact c;
      if (t.source >= 0) {
        c = s.contacts[t.source];
      } else {
        c.i = static_cast<std::int32_t>(t.i);
        c.j = static_cast<std::int32_t>(t.j);
        c.branch = t.branch;
        // On the line of centres, where the overlap splits (docs/model.md §6).
        c.point = sub(add(s.position[t.i], out.displacement[t.i]), scale(t.ri - 0.5 * t.overlap, t.n()));
      }
      c.force = df;
      c.sliding = t.status == Status::sliding;
      out.contacts.push_back(c);
    } else {
      WallContact c;
      if (t.source >= 0) {
        c = s.wall_contacts[t.source];
      } else {
        c.i = static_cast<std::int32_t>(t.i);
        c.wall = t.wall;
        c.branch = t.branch;
        c.point = sub(add(s.position[t.i], out.displacement[t.i]), t.branch);
      }
      c.force = df;
      c.sliding = t.status == Status::sliding;
      out.wall_contacts.push_back(c);
    }
  }
}

// The quasi-static path: `load_steps` equal increments of the load, each
// halved while its active set does not settle (at most max_halvings times,
// max_solves rounds in all), their displacements and rotations summed into
// `out`. `step`, the increment's fraction of the load, is read by the watch
// of near contacts (before_accept).
void follow_load_path(ActiveSet& set, const std::vector<Vec3>& load, const LinearOptions& options, double& step,
                      LinearResponse& out) {
  const long n = static_cast<long>(load.size());
  std::vector<double> u;
  double done = 0;
  int halvings = 0;
  while (done < 1 - 1e-12) {
    step = std::min(step, 1 - done);
    std::vector<Vec3> part(load.size());
    for (std::size_t p = 0; p < load.size(); ++p) part[p] = scale(step, load[p]);
    if (!set.increment(part, u)) {
      if (halvings == options.max_halvings || out.active_set_rounds >= options.max_solves) {
        out.active_set_converged = false;
        break;
      }
      ++halvings;
      step *= 0.5;
      continue;
    }
    ++out.increments;
    done += step;
    for (long p = 0; p < n; ++p)
      for (int a = 0; a < 3; ++a) {
        out.displacement[p][a] += u[6 * p + a];
        out.rotation[p][a] += u[6 * p + 3 + a];
      }
  }
}

}  // namespace

LinearResponse linear_response(const Snapshot& s, const DemConfig& config, const std::vector<Vec3>& load,
                               const LinearOptions& options) {
  const long n = static_cast<long>(s.size());
  if (static_cast<long>(load.size()) != n) throw std::invalid_argument("linear_response: load size");
  if (options.load_steps < 1) throw std::invalid_argument("linear_response: load_steps < 1");
  LinearResponse out;

  std::vector<Tracked> tracked = settled_network(s, config);
  for (const auto& t : tracked) (t.status == Status::stuck && t.kt > 0 ? out.sticking : out.sliding) += 1;
  out.settled_contacts = static_cast<long>(s.contacts.size());
  out.settled_wall_contacts = static_cast<long>(s.wall_contacts.size());

  // The active set (docs/static_routes.md: contacts that open, close from gaps, reach the
  // Coulomb limit). The settled network holds contacts of every strength,
  // down to overlaps of 1e-11 d carrying 1e-6 mg, far less than the force
  // changes a 0.01 mg load brings (the 7 x 7 x 14 box, mu = 1: the plain
  // linear answer puts top-layer contacts into tension or 10x beyond mu F_n);
  // and pairs a few 1e-6 d apart close under 1 mg (the frictionless 7 box:
  // 9.3e-2 off dynamics without them).
  double total_load = 0;
  for (const auto& f : load) total_load += norm(f);
  ActiveSet set(n, std::move(tracked), options, total_load, out);

  // Near contacts, watched once the first solve tells how far things move.
  double step = 1.0 / options.load_steps;  // of the load, along the path
  double near_gap = options.near_gap;
  bool near_added = !options.active_set || !options.near_contacts;
  const auto add_near = [&](double max_gap) {
    const std::vector<Tracked> near = near_network(s, config, max_gap);
    for (const Tracked& t : near) set.watch(t);
    out.candidates += static_cast<long>(near.size());
  };
  set.before_accept = [&](const std::vector<double>& u) {
    if (near_added) return false;
    near_added = true;
    if (near_gap <= 0) {
      double umax = 0;
      for (long p = 0; p < n; ++p) umax = std::max(umax, std::hypot(u[6 * p], u[6 * p + 1], u[6 * p + 2]));
      // Twice the largest displacement bounds any relative approach; the
      // later increments move about as far again each.
      near_gap = 4 * umax / step;
    }
    add_near(near_gap);
    return true;
  };

  out.displacement.assign(n, Vec3{0, 0, 0});
  out.rotation.assign(n, Vec3{0, 0, 0});
  try {
    follow_load_path(set, load, options, step, out);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("linear response: ") + e.what() + "; use the dynamics route");
  }
  if (out.active_set_converged && options.active_set && options.near_contacts && options.near_gap <= 0) {
    double umax = 0;
    for (const auto& d : out.displacement) umax = std::max(umax, norm(d));
    if (2 * umax > near_gap) {
      // Moved further than the watched gaps: once more with wider ones.
      LinearOptions wider = options;
      wider.near_gap = 4 * umax;
      return linear_response(s, config, load, wider);
    }
  }

  record_contacts(set.tracked(), s, out);
  return out;
}

Snapshot apply_response(const Snapshot& settled, const LinearResponse& r) {
  Snapshot s = settled;
  for (std::size_t p = 0; p < s.size(); ++p) s.position[p] = add(s.position[p], r.displacement[p]);
  for (std::size_t k = 0; k < r.contacts.size(); ++k) {
    if (k >= s.contacts.size()) {
      s.contacts.push_back(r.contacts[k]);  // closed from a gap: whole force, current geometry
      continue;
    }
    auto& c = s.contacts[k];
    c.force = add(c.force, r.contacts[k].force);
    c.sliding = r.contacts[k].sliding;
    const Vec3 du = sub(r.displacement[c.i], r.displacement[c.j]);
    c.branch = add(c.branch, du);
    c.point = add(c.point, scale(0.5, add(r.displacement[c.i], r.displacement[c.j])));
  }
  for (std::size_t k = 0; k < r.wall_contacts.size(); ++k) {
    if (k >= s.wall_contacts.size()) {
      s.wall_contacts.push_back(r.wall_contacts[k]);
      continue;
    }
    auto& c = s.wall_contacts[k];
    c.force = add(c.force, r.wall_contacts[k].force);
    c.sliding = r.wall_contacts[k].sliding;
    const Vec3 du = r.displacement[c.i];
    const Vec3 n = unit(c.branch);
    // The contact point slides with the particle on the plane; the branch follows the normal gap.
    c.point = add(c.point, project(n, du));
    c.branch = add(c.branch, scale(dot(n, du), n));
  }
  return s;
}

}  // namespace cvd::dem
