#pragma once
// The stiffness of a contact network (the linearised law of
// contact_stiffness.hpp summed over its contacts) in translations and
// rotations, factorised once and solved for force-and-torque right-hand
// sides. Shared by the linear route (one solve about a settled state) and the
// minimiser (Newton steps about the current iterate).
//
// Unknowns: the translations of every particle with a contact and the
// rotations of every particle with a contact that has tangential stiffness;
// the others are held (rattlers, free rotations). The symmetric part of K is
// factorised (CHOLMOD supernodal LLT, Eigen's LDLT when it is not positive
// definite); the small non-symmetric geometric terms are taken in by defect
// correction against the full K.
#include <memory>
#include <string>
#include <vector>

#include "dem/static/network_stiffness.hpp"

namespace cvd::dem {

class NetworkSolver {
 public:
  // Throws std::runtime_error when the stiffness is singular.
  NetworkSolver(long particles, const std::vector<NetworkContact>& contacts);
  ~NetworkSolver();
  NetworkSolver(const NetworkSolver&) = delete;
  NetworkSolver& operator=(const NetworkSolver&) = delete;

  struct Solution {
    std::vector<double> u;  // 6 per particle: translation [d], rotation [rad]; 0 where held
    int corrections = 0;    // defect-correction sweeps
    double residual = 0;    // |K u - b| / |b| over the unknowns
  };
  // Solves K u = b, b = 6 per particle (force [mg], torque [mgd]); the
  // components of held unknowns are ignored. max_corrections = 1 is one solve
  // with the symmetric factor (a quasi-Newton step). Throws when the
  // correction stalls or diverges.
  Solution solve(const std::vector<double>& b, double tolerance, int max_corrections) const;

  long dofs() const;
  long rattlers() const { return rattlers_; }
  bool has_dof(long particle, int component) const { return index_[6 * particle + component] >= 0; }
  const std::string& factorisation() const { return factorisation_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<long> index_;
  long rattlers_ = 0;
  std::string factorisation_;
};

}  // namespace cvd::dem
