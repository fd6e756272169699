#pragma once
// The 3-vector of every module: positions, forces, displacements, grid
// steps (x, y, z in the units of docs/model.md §1). A plain array, so that
// the DEM's files, the CG grids and the FEM's sample points pass between
// modules as they are. The pair kernel's lane-typed evaluator keeps its own
// (law::Vec in dem/contact_law.hpp: one component per SIMD lane).
#include <array>

namespace cvd {

using Vec3 = std::array<double, 3>;

}  // namespace cvd
