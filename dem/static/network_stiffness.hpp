#pragma once
// The stiffness matrix of a contact network: the linearised law of
// contact_stiffness.hpp summed over its contacts, in translations and
// rotations. K = -(d internal force / d body increment): it is not
// symmetric where contacts carry force (the geometric terms). The one
// assembly that NetworkSolver factorises and the tests check against finite
// differences of the DEM forces.
#include <Eigen/SparseCore>

#include <vector>

#include "dem/static/contact_stiffness.hpp"

namespace cvd::dem {

struct NetworkContact {
  stiffness::ContactState state;
  long i = 0, j = -1;  // j = -1: a wall
};

// K over a numbering of the body unknowns: index[6 p + k] is the row and
// column of particle p's unknown k (0-2 translation, 3-5 rotation), or -1
// for a held unknown, whose rows and columns are left out; `size` unknowns.
Eigen::SparseMatrix<double> assemble_stiffness(const std::vector<NetworkContact>& contacts,
                                               const std::vector<long>& index, long size);

// The full K over 6 unknowns per particle, row and column 6 p + k.
Eigen::SparseMatrix<double> network_stiffness(long particles,
                                              const std::vector<NetworkContact>& contacts);

}  // namespace cvd::dem
