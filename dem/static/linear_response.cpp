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

LinearResponse linear_response(const Snapshot& s, const DemConfig& config,
                               const std::vector<Vec3>& load) {
  const long n = static_cast<long>(s.size());
  if (static_cast<long>(load.size()) != n) throw std::invalid_argument("linear_response: load size");
  LinearResponse out;

  std::vector<ContactState> pair_states, wall_states;
  std::vector<NetworkContact> network;
  for (const auto& c : s.contacts) {
    pair_states.push_back(state_of(c.force, c.branch, s.radius[c.i], s.radius[c.j], config.contact,
                                   c.sliding, false));
    network.push_back({pair_states.back(), c.i, c.j});
    (pair_states.back().kt > 0 ? out.sticking : out.sliding) += 1;
  }
  for (const auto& c : s.wall_contacts) {
    wall_states.push_back(state_of(c.force, c.branch, s.radius[c.i], 0.0, config.wall[c.wall],
                                   c.sliding, true));
    network.push_back({wall_states.back(), c.i, -1});
    (wall_states.back().kt > 0 ? out.sticking : out.sliding) += 1;
  }
  std::vector<double> b(6 * n, 0.0);
  for (long p = 0; p < n; ++p)
    for (int a = 0; a < 3; ++a) b[6 * p + a] = load[p][a];

  NetworkSolver::Solution sol;
  try {
    const NetworkSolver solver(n, network);
    out.dofs = solver.dofs();
    out.rattlers = solver.rattlers();
    out.factorisation = solver.factorisation();
    for (long p = 0; p < n; ++p)
      for (int a = 0; a < 3; ++a)
        if (load[p][a] != 0 && !solver.has_dof(p, a))
          throw std::runtime_error(fmt::format("loaded particle {} has no contacts", p));
    sol = solver.solve(b, 1e-12, 50);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("linear response: ") + e.what() + "; use the dynamics route");
  }
  out.corrections = sol.corrections;
  out.residual = sol.residual;

  out.displacement.assign(n, Vec3{0, 0, 0});
  out.rotation.assign(n, Vec3{0, 0, 0});
  for (long p = 0; p < n; ++p)
    for (int a = 0; a < 3; ++a) {
      out.displacement[p][a] = sol.u[6 * p + a];
      out.rotation[p][a] = sol.u[6 * p + 3 + a];
    }
  const V3 zero{0, 0, 0};
  for (std::size_t k = 0; k < s.contacts.size(); ++k) {
    PairContact c = s.contacts[k];
    const auto inc = stiffness::increment(pair_states[k], out.displacement[c.i], out.rotation[c.i],
                                          out.displacement[c.j], out.rotation[c.j]);
    c.force = inc.force_i;
    out.contacts.push_back(c);
  }
  for (std::size_t k = 0; k < s.wall_contacts.size(); ++k) {
    WallContact c = s.wall_contacts[k];
    c.force = stiffness::increment(wall_states[k], out.displacement[c.i], out.rotation[c.i], zero, zero).force_i;
    out.wall_contacts.push_back(c);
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
