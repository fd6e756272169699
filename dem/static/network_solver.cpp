#include "dem/static/network_solver.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>
#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace cvd::dem {
namespace {

using SparseMatrix = Eigen::SparseMatrix<double>;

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
  impl_->stiff = assemble_stiffness(contacts, index_, count);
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
