#include "dem/static/network_stiffness.hpp"

#include <numeric>

namespace cvd::dem {
namespace {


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
      Vec3 u[4] = {};  // du_i, dth_i, du_j, dth_j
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

Eigen::SparseMatrix<double> assemble_stiffness(const std::vector<NetworkContact>& contacts,
                                               const std::vector<long>& index, long size) {
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(contacts.size() * 100);
  for (const auto& c : contacts) add_contact(c, index, triplets);
  Eigen::SparseMatrix<double> k(size, size);
  k.setFromTriplets(triplets.begin(), triplets.end());
  return k;
}

Eigen::SparseMatrix<double> network_stiffness(long particles,
                                              const std::vector<NetworkContact>& contacts) {
  std::vector<long> index(6 * particles);
  std::iota(index.begin(), index.end(), 0L);
  return assemble_stiffness(contacts, index, 6 * particles);
}

}  // namespace cvd::dem
