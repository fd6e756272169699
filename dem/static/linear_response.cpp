#include "dem/static/linear_response.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "dem/static/contact_stiffness.hpp"
#include "dem/static/network_solver.hpp"

namespace cvd::dem {
namespace {

using stiffness::ContactState;
using stiffness::V3;

V3 unit(const Vec3& v) {
  const double r = std::sqrt(stiffness::dot(v, v));
  return stiffness::scale(1.0 / r, v);
}

// The standing state of a contact from its recorded force and branch.
ContactState state_of(const Vec3& force, const Vec3& branch, double ri, double rj,
                      const ContactParameters& law, bool sliding, bool wall) {
  ContactState c;
  c.n = unit(branch);
  c.r = std::sqrt(stiffness::dot(branch, branch));
  c.f_normal = stiffness::dot(force, c.n);
  c.f_tangential = stiffness::project(c.n, force);
  c.ri = ri;
  c.rj = rj;
  c.kn = law.kn;
  c.kt = (law.mu > 0 && !sliding) ? law.kt : 0.0;
  c.wall = wall;
  return c;
}

}  // namespace

namespace {

// One contact of the settled snapshot in the active-set iteration.
enum class Status : char { stuck, sliding, open };

struct Tracked {
  ContactState state;  // standing state (kt as settled: 0 when sliding or frictionless)
  long i, j;           // j = -1: a wall
  double mu;
  Status status = Status::stuck;
  V3 cap_force{0, 0, 0};  // sliding: the tangential force it carries, mu F_n along the trial
};

// The force and torques one contact adds to its bodies when its tangential
// force changes by dft (torque_i = -R_i n x F_t, physics.md §3).
void add_tangential(std::vector<double>& b, const Tracked& t, const V3& dft) {
  const V3 lever = stiffness::cross(t.state.n, dft);
  for (int a = 0; a < 3; ++a) {
    b[6 * t.i + a] += dft[a];
    b[6 * t.i + 3 + a] -= t.state.ri * lever[a];
    if (t.j >= 0) {
      b[6 * t.j + a] -= dft[a];
      b[6 * t.j + 3 + a] -= t.state.rj * lever[a];
    }
  }
}

}  // namespace

LinearResponse linear_response(const Snapshot& s, const DemConfig& config,
                               const std::vector<Vec3>& load, const LinearOptions& options) {
  const long n = static_cast<long>(s.size());
  if (static_cast<long>(load.size()) != n) throw std::invalid_argument("linear_response: load size");
  LinearResponse out;

  std::vector<Tracked> tracked;
  for (const auto& c : s.contacts)
    tracked.push_back({state_of(c.force, c.branch, s.radius[c.i], s.radius[c.j], config.contact,
                                c.sliding, false),
                       c.i, c.j, config.contact.mu});
  for (const auto& c : s.wall_contacts)
    tracked.push_back({state_of(c.force, c.branch, s.radius[c.i], 0.0, config.wall[c.wall],
                                c.sliding, true),
                       c.i, -1, config.wall[c.wall].mu});
  for (const auto& t : tracked) (t.state.kt > 0 ? out.sticking : out.sliding) += 1;

  // The active set (issue 7: contacts that open, contacts that reach the
  // Coulomb limit). The settled network holds contacts of every strength,
  // down to overlaps of 1e-11 d carrying 1e-6 mg, far less than the force
  // changes a 0.01 mg load brings (measured on the 7 x 7 x 14 box, mu = 1:
  // top-layer contacts go to tension or beyond mu F_n by 10x in the plain
  // linear answer, and its base map is 1e-3 from dynamics at every load from
  // 0.01 to 0.1 mg). So: solve, open the contacts the answer puts in
  // tension (their standing force is released onto their bodies), let the
  // ones beyond the cone slide (no tangential stiffness; they carry mu F_n
  // along the trial direction), and solve again until no contact changes.
  const auto solve_set = [&](NetworkSolver::Solution& sol, std::string& factorisation) {
    std::vector<NetworkContact> network;
    std::vector<double> b(6 * n, 0.0);
    for (long p = 0; p < n; ++p)
      for (int a = 0; a < 3; ++a) b[6 * p + a] = load[p][a];
    for (const auto& t : tracked) {
      if (t.status == Status::open) {
        // Its whole standing force and torque are released onto its bodies.
        const V3 fn0 = stiffness::scale(t.state.f_normal, t.state.n);
        for (int a = 0; a < 3; ++a) {
          b[6 * t.i + a] -= fn0[a];
          if (t.j >= 0) b[6 * t.j + a] += fn0[a];
        }
        add_tangential(b, t, stiffness::scale(-1.0, t.state.f_tangential));
        continue;
      }
      NetworkContact nc{t.state, t.i, t.j};
      if (t.status == Status::sliding) {
        nc.state.kt = 0;
        add_tangential(b, t, stiffness::sub(t.cap_force, t.state.f_tangential));
      }
      network.push_back(nc);
    }
    const NetworkSolver solver(n, network);
    out.dofs = solver.dofs();
    out.rattlers = solver.rattlers();
    factorisation = solver.factorisation();
    // (A torque on a particle whose contacts all slide has nothing to hold
    // it; it is dropped: such a particle spins until a contact sticks.)
    for (long p = 0; p < n; ++p)
      for (int a = 0; a < 3; ++a)
        if (b[6 * p + a] != 0 && !solver.has_dof(p, a))
          throw std::runtime_error(fmt::format("particle {} is loaded and has no contacts", p));
    sol = solver.solve(b, 1e-12, 50);
  };

  double total_load = 0;
  for (const auto& f : load) total_load += std::sqrt(stiffness::dot(f, f));
  NetworkSolver::Solution sol;
  out.displacement.assign(n, Vec3{0, 0, 0});
  out.rotation.assign(n, Vec3{0, 0, 0});
  const V3 zero{0, 0, 0};
  std::vector<stiffness::Increment> inc(tracked.size());
  try {
    for (int round = 0;; ++round) {
      solve_set(sol, out.factorisation);
      out.corrections = sol.corrections;
      out.residual = sol.residual;
      for (long p = 0; p < n; ++p)
        for (int a = 0; a < 3; ++a) {
          out.displacement[p][a] = sol.u[6 * p + a];
          out.rotation[p][a] = sol.u[6 * p + 3 + a];
        }
      // The contacts' new forces, and what changes.
      int changes = 0;
      for (std::size_t k = 0; k < tracked.size(); ++k) {
        Tracked& t = tracked[k];
        ContactState st = t.state;
        if (t.status != Status::stuck) st.kt = 0;
        const V3 du_j = t.j >= 0 ? out.displacement[t.j] : zero, dth_j = t.j >= 0 ? out.rotation[t.j] : zero;
        inc[k] = stiffness::increment(st, out.displacement[t.i], out.rotation[t.i], du_j, dth_j);
        if (!options.active_set) continue;
        const V3 du = stiffness::sub(out.displacement[t.i], du_j);
        // Overlap after the response; the normal force follows it.
        const double overlap = t.state.f_normal / t.state.kn - stiffness::dot(t.state.n, du);
        if (t.status == Status::open) {
          if (overlap > 0) t.status = Status::stuck, ++changes;
          continue;
        }
        if (overlap <= 0) {
          t.status = Status::open;
          ++changes;
          continue;
        }
        const double fn = t.state.kn * overlap;
        if (t.mu <= 0 || t.state.kt <= 0) continue;  // no friction, or sliding since the settle
        // The elastic trial of the tangential force: F_t0 - k_t ds,
        // ds = P du - (R_i dth_i + R_j dth_j) x n (contact_stiffness.hpp).
        const V3 spin = stiffness::add(stiffness::scale(t.state.ri, out.rotation[t.i]),
                                       stiffness::scale(t.state.rj, dth_j));
        const V3 ds = stiffness::sub(stiffness::project(t.state.n, du), stiffness::cross(spin, t.state.n));
        const V3 trial = stiffness::sub(t.state.f_tangential, stiffness::scale(t.state.kt, ds));
        const double trial_mag = std::sqrt(stiffness::dot(trial, trial));
        if (t.status == Status::stuck && trial_mag > t.mu * fn) {
          t.status = Status::sliding;
          ++changes;
        }
        if (t.status == Status::sliding) {
          // mu F_n along the trial direction, lagged by one solve.
          const V3 cap = trial_mag > 0 ? stiffness::scale(t.mu * fn / trial_mag, trial) : zero;
          const V3 moved = stiffness::sub(cap, t.cap_force);
          if (std::sqrt(stiffness::dot(moved, moved)) > options.relative_force_tol * total_load) ++changes;
          t.cap_force = cap;
        }
      }
      out.active_set_rounds = round + 1;
      if (changes == 0) break;
      if (round + 1 == options.max_rounds) {
        out.active_set_converged = false;
        break;
      }
    }
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("linear response: ") + e.what() + "; use the dynamics route");
  }

  out.opened = out.slid = 0;
  for (std::size_t k = 0; k < tracked.size(); ++k) {
    const Tracked& t = tracked[k];
    V3 df = inc[k].force_i;
    if (t.status == Status::open) {
      df = stiffness::scale(-1.0, stiffness::add(stiffness::scale(t.state.f_normal, t.state.n), t.state.f_tangential));
      ++out.opened;
    } else if (t.status == Status::sliding) {
      df = stiffness::add(df, stiffness::sub(t.cap_force, t.state.f_tangential));
      ++out.slid;
    }
    if (k < s.contacts.size()) {
      PairContact c = s.contacts[k];
      c.force = df;
      c.sliding = t.status == Status::sliding;
      out.contacts.push_back(c);
    } else {
      WallContact c = s.wall_contacts[k - s.contacts.size()];
      c.force = df;
      c.sliding = t.status == Status::sliding;
      out.wall_contacts.push_back(c);
    }
  }
  return out;
}

Snapshot apply_response(const Snapshot& settled, const LinearResponse& r) {
  Snapshot s = settled;
  for (std::size_t p = 0; p < s.size(); ++p)
    s.position[p] = stiffness::add(s.position[p], r.displacement[p]);
  for (std::size_t k = 0; k < s.contacts.size(); ++k) {
    auto& c = s.contacts[k];
    c.force = stiffness::add(c.force, r.contacts[k].force);
    const V3 du = stiffness::sub(r.displacement[c.i], r.displacement[c.j]);
    c.branch = stiffness::add(c.branch, du);
    c.point = stiffness::add(c.point, stiffness::scale(0.5, stiffness::add(r.displacement[c.i], r.displacement[c.j])));
  }
  for (std::size_t k = 0; k < s.wall_contacts.size(); ++k) {
    auto& c = s.wall_contacts[k];
    c.force = stiffness::add(c.force, r.wall_contacts[k].force);
    const V3 du = r.displacement[c.i];
    const V3 n = unit(c.branch);
    // The contact point slides with the particle on the plane; the branch follows the normal gap.
    c.point = stiffness::add(c.point, stiffness::project(n, du));
    c.branch = stiffness::add(c.branch, stiffness::scale(stiffness::dot(n, du), n));
  }
  return s;
}

}  // namespace cvd::dem
