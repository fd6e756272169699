#include "dem/static/network_solver.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace cvd::dem {
namespace {

using SparseMatrix = Eigen::SparseMatrix<double>;
using stiffness::V3;

// Columns of the contact Jacobian, one body unknown at a time: the law is
// linear, so its response to unit increments is its matrix.
void add_contact(const NetworkContact& nc, const std::vector<long>& index,
                 std::vector<Eigen::Triplet<double>>& triplets) {
  const auto& c = nc.state;
  const long i = nc.i, j = nc.j;
  const int bodies = c.wall ? 1 : 2;
  for (int body = 0; body < bodies; ++body) {
    for (int k = 0; k < 6; ++k) {
      const long col = index[6 * (body == 0 ? i : j) + k];
      if (col < 0) continue;
      V3 u[4] = {};  // du_i, dth_i, du_j, dth_j
      u[2 * body + k / 3][k % 3] = 1.0;
      const auto inc = stiffness::increment(c, u[0], u[1], u[2], u[3]);
      // K = -(d internal force / d unknown).
      auto put = [&](long p, int comp, double v) {
        const long row = index[6 * p + comp];
        if (row >= 0 && v != 0) triplets.emplace_back(row, col, -v);
      };
      for (int a = 0; a < 3; ++a) {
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

}  // namespace

struct NetworkSolver::Impl {
  SparseMatrix stiff;
  Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower> cholmod;
  Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower> ldlt;
  bool use_cholmod = true;
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const {
    return use_cholmod ? Eigen::VectorXd(cholmod.solve(b)) : Eigen::VectorXd(ldlt.solve(b));
  }
};

NetworkSolver::NetworkSolver(long n, const std::vector<NetworkContact>& contacts)
    : impl_(std::make_unique<Impl>()) {
  std::vector<char> touches(n, 0), turns(n, 0);
  for (const auto& c : contacts) {
    touches[c.i] = 1;
    if (c.state.kt > 0) turns[c.i] = 1;
    if (c.j >= 0) {
      touches[c.j] = 1;
      if (c.state.kt > 0) turns[c.j] = 1;
    }
  }
  index_.assign(6 * n, -1);
  long count = 0;
  for (long p = 0; p < n; ++p) {
    if (!touches[p]) {
      ++rattlers_;
      continue;
    }
    for (int k = 0; k < 6; ++k)
      if (k < 3 || turns[p]) index_[6 * p + k] = count++;
  }
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(contacts.size() * 100);
  for (const auto& c : contacts) add_contact(c, index_, triplets);
  impl_->stiff.resize(count, count);
  impl_->stiff.setFromTriplets(triplets.begin(), triplets.end());
  const SparseMatrix symmetric = 0.5 * (impl_->stiff + SparseMatrix(impl_->stiff.transpose()));
  factorisation_ = "CHOLMOD supernodal LLT";
  impl_->cholmod.compute(symmetric);
  if (impl_->cholmod.info() != Eigen::Success) {
    impl_->use_cholmod = false;
    impl_->ldlt.compute(symmetric);
    if (impl_->ldlt.info() != Eigen::Success)
      throw std::runtime_error(
          "the contact-network stiffness is singular (a floppy mode: a particle or cluster "
          "held by too few contacts)");
    factorisation_ = "Eigen simplicial LDLT (matrix not positive definite)";
  }
}

NetworkSolver::~NetworkSolver() = default;

long NetworkSolver::dofs() const { return impl_->stiff.rows(); }

NetworkSolver::Solution NetworkSolver::solve(const std::vector<double>& b, double tolerance,
                                             int max_corrections) const {
  const long n = static_cast<long>(index_.size() / 6);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(dofs());
  for (std::size_t k = 0; k < index_.size(); ++k)
    if (index_[k] >= 0) f[index_[k]] = b[k];
  Solution out;
  const double fnorm = f.norm();
  Eigen::VectorXd u = Eigen::VectorXd::Zero(dofs());
  out.residual = fnorm > 0 ? 1.0 : 0.0;
  // u += S^-1 (f - K u): S the symmetric part, K the full stiffness.
  while (fnorm > 0 && out.residual > tolerance && out.corrections < max_corrections) {
    u += impl_->solve(f - impl_->stiff * u);
    ++out.corrections;
    const double next = (f - impl_->stiff * u).norm() / fnorm;
    if (!std::isfinite(next) || (out.corrections > 3 && next > out.residual))
      throw std::runtime_error(fmt::format(
          "defect correction diverges (residual {:.3g}); the geometric terms dominate", next));
    out.residual = next;
  }
  if (max_corrections > 1 && out.residual > tolerance)
    throw std::runtime_error(fmt::format(
        "defect correction stalled at relative residual {:.3g} after {} sweeps", out.residual,
        out.corrections));
  out.u.assign(6 * n, 0.0);
  for (std::size_t k = 0; k < index_.size(); ++k)
    if (index_[k] >= 0) out.u[k] = u[index_[k]];
  return out;
}

}  // namespace cvd::dem
