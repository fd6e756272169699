#include "dem/static/linear_response.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "dem/static/contact_stiffness.hpp"

namespace cvd::dem {
namespace {

using stiffness::ContactState;
using stiffness::V3;
using SparseMatrix = Eigen::SparseMatrix<double>;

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

// Global unknown of particle p's component k (0-2 translation, 3-5 rotation), or -1.
struct DofMap {
  std::vector<long> index;  // 6 per particle
  long count = 0;
  long at(long p, int k) const { return index[6 * p + k]; }
};

// Columns of the contact Jacobian, one body unknown at a time: the law is
// linear, so its response to unit increments is its matrix.
void add_contact(const ContactState& c, long i, long j, const DofMap& dofs,
                 std::vector<Eigen::Triplet<double>>& triplets) {
  const int bodies = c.wall ? 1 : 2;
  for (int body = 0; body < bodies; ++body) {
    for (int k = 0; k < 6; ++k) {
      const long col = dofs.at(body == 0 ? i : j, k);
      if (col < 0) continue;
      V3 u[4] = {};  // du_i, dth_i, du_j, dth_j
      u[2 * body + k / 3][k % 3] = 1.0;
      const auto inc = stiffness::increment(c, u[0], u[1], u[2], u[3]);
      // K = -(d internal force / d unknown).
      for (int a = 0; a < 3; ++a) {
        auto put = [&](long p, int comp, double v) {
          const long row = dofs.at(p, comp);
          if (row >= 0 && v != 0) triplets.emplace_back(row, col, -v);
        };
        put(i, a, inc.force_i[a]);
        put(i, 3 + a, inc.torque_i[a]);
        if (!c.wall) {
          put(j, a, -inc.force_i[a]);
          put(j, 3 + a, inc.torque_j[a]);
        }
      }
    }
  }
}

template <typename Solver>
bool factorise(Solver& solver, const SparseMatrix& a) {
  solver.compute(a);
  return solver.info() == Eigen::Success;
}

}  // namespace

LinearResponse linear_response(const Snapshot& s, const DemConfig& config,
                               const std::vector<Vec3>& load) {
  const long n = static_cast<long>(s.size());
  if (static_cast<long>(load.size()) != n) throw std::invalid_argument("linear_response: load size");
  LinearResponse out;

  // Which unknowns exist: translations of particles that touch something,
  // rotations of particles with at least one contact with tangential stiffness.
  std::vector<ContactState> pair_states, wall_states;
  std::vector<char> touches(n, 0), turns(n, 0);
  for (const auto& c : s.contacts) {
    pair_states.push_back(state_of(c.force, c.branch, s.radius[c.i], s.radius[c.j], config.contact,
                                   c.sliding, false));
    touches[c.i] = touches[c.j] = 1;
    if (pair_states.back().kt > 0) turns[c.i] = turns[c.j] = 1, ++out.sticking;
    else ++out.sliding;
  }
  for (const auto& c : s.wall_contacts) {
    wall_states.push_back(state_of(c.force, c.branch, s.radius[c.i], 0.0, config.wall[c.wall],
                                   c.sliding, true));
    touches[c.i] = 1;
    if (wall_states.back().kt > 0) turns[c.i] = 1, ++out.sticking;
    else ++out.sliding;
  }
  DofMap dofs;
  dofs.index.assign(6 * n, -1);
  for (long p = 0; p < n; ++p) {
    if (!touches[p]) {
      ++out.rattlers;
      continue;
    }
    for (int k = 0; k < 6; ++k)
      if (k < 3 || turns[p]) dofs.index[6 * p + k] = dofs.count++;
  }
  out.dofs = dofs.count;

  std::vector<Eigen::Triplet<double>> triplets;
  for (std::size_t k = 0; k < s.contacts.size(); ++k)
    add_contact(pair_states[k], s.contacts[k].i, s.contacts[k].j, dofs, triplets);
  for (std::size_t k = 0; k < s.wall_contacts.size(); ++k)
    add_contact(wall_states[k], s.wall_contacts[k].i, -1, dofs, triplets);
  SparseMatrix stiff(dofs.count, dofs.count);
  stiff.setFromTriplets(triplets.begin(), triplets.end());
  const SparseMatrix symmetric = 0.5 * (stiff + SparseMatrix(stiff.transpose()));

  Eigen::VectorXd f = Eigen::VectorXd::Zero(dofs.count);
  for (long p = 0; p < n; ++p)
    for (int a = 0; a < 3; ++a) {
      if (load[p][a] == 0) continue;
      if (dofs.at(p, a) < 0)
        throw std::runtime_error(fmt::format("linear response: loaded particle {} has no contacts", p));
      f[dofs.at(p, a)] = load[p][a];
    }

  // Factorise the symmetric part; correct for the rest: u += S^-1 (f - K u).
  Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower> cholmod;
  Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower> ldlt;
  bool use_cholmod = factorise(cholmod, symmetric);
  out.factorisation = "CHOLMOD supernodal LLT";
  if (!use_cholmod) {
    if (!factorise(ldlt, symmetric))
      throw std::runtime_error(
          "linear response: the contact-network stiffness is singular (a floppy mode: "
          "a particle or cluster held by too few contacts); use the dynamics route");
    out.factorisation = "Eigen simplicial LDLT (matrix not positive definite)";
  }
  auto solve = [&](const Eigen::VectorXd& b) -> Eigen::VectorXd {
    return use_cholmod ? Eigen::VectorXd(cholmod.solve(b)) : Eigen::VectorXd(ldlt.solve(b));
  };
  const double fnorm = f.norm();
  Eigen::VectorXd u = Eigen::VectorXd::Zero(dofs.count);
  out.residual = fnorm > 0 ? 1.0 : 0.0;
  constexpr double tolerance = 1e-12;
  constexpr int max_corrections = 50;
  while (fnorm > 0 && out.residual > tolerance) {
    if (out.corrections == max_corrections)
      throw std::runtime_error(fmt::format(
          "linear response: defect correction stalled at relative residual {:.3g} after {} sweeps",
          out.residual, out.corrections));
    const Eigen::VectorXd r = f - stiff * u;
    u += solve(r);
    ++out.corrections;
    const double next = (f - stiff * u).norm() / fnorm;
    if (!std::isfinite(next) || (out.corrections > 3 && next > out.residual))
      throw std::runtime_error(fmt::format(
          "linear response: defect correction diverges (residual {:.3g}); the geometric "
          "terms dominate, use the dynamics route", next));
    out.residual = next;
  }

  out.displacement.assign(n, Vec3{0, 0, 0});
  out.rotation.assign(n, Vec3{0, 0, 0});
  for (long p = 0; p < n; ++p)
    for (int a = 0; a < 3; ++a) {
      if (dofs.at(p, a) >= 0) out.displacement[p][a] = u[dofs.at(p, a)];
      if (dofs.at(p, 3 + a) >= 0) out.rotation[p][a] = u[dofs.at(p, 3 + a)];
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
