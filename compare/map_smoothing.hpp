#pragma once
// In-plane Gaussian smoothing of a map sampled on a full structured grid,
// with the in-plane marginal of the CG kernel, exp(-r^2/w^2)/(pi w^2),
// cut at 3 w and taken as zero outside the grid (as the DEM field is zero
// outside the box). Separable: rows, then columns. Used to set a pointwise
// continuum map (FEM) beside a coarse-grained DEM map; it smooths in the
// plane only, not in depth (the FEM field is sampled on the plane alone).
#include <optional>

#include "compare/profile.hpp"

namespace cvd::compare {

// nullopt when the points do not form a full structured grid.
std::optional<ScalarMap> smooth_in_plane(const ScalarMap& m, double omega);

}  // namespace cvd::compare
