#pragma once
// In-plane Gaussian smoothing of a map sampled on a full structured grid,
// with the in-plane marginal of the CG kernel, exp(-r^2/w^2)/(pi w^2),
// cut at 3 w and taken as zero outside the grid (as the DEM field is zero
// outside the box). Separable: rows, then columns. Used to set a pointwise
// continuum map (FEM) beside a coarse-grained DEM map; it smooths in the
// plane only, not in depth (the FEM field is sampled on the plane alone).
#include <functional>
#include <optional>
#include <vector>

#include "compare/profile.hpp"

namespace cvd::compare {

// ---- The full 3-D kernel average (like with like for the DEM) ----------
// The DEM's coarse-grained field at x is integral phi(x - y) sigma(y) dy over
// the material, with the CG kernel (dem/cg/gaussian_kernel.hpp, docs/model.md §6)
//   phi(R) = exp(-|R|^2/w^2) / (pi^(3/2) w^3 M3(c)),  |R| < c w,
//   M3(c) = erf(c) - (2c/sqrt(pi)) e^{-c^2}  (its mass inside the sphere),
// renormalised once over the whole sphere, so that where the sphere pokes
// out of the packing (below the base, above the top) that part simply sees
// no material. A continuum field is averaged the same way: sampled on
// horizontal planes at Gauss-Legendre depths over the part of
// [z - c w, z + c w] inside the material [z_lo, z_hi], and on each plane
// summed over the grid nodes inside the disc of radius sqrt(c^2 w^2 - t^2)
// with trapezoid weights (the grid runs wall to wall; nothing outside it).

// Gauss-Legendre heights and weights for the depth integral at height z.
struct DepthNodes {
  std::vector<double> z, weight;
};
DepthNodes kernel_depth_nodes(double z, double omega, double cutoff, double z_lo, double z_hi, int n = 16);

// On a vertical wall plane (side_xlo ...) the same average runs with the
// roles turned: the grid is (a, z) in the wall (a = y or x), which ends at
// the base and the top as the material does, and the "depth" nodes are
// distances s into the box from the wall, 0 <= s <= min(c w, box width):
// nothing outside the box. These are those nodes; the field is sampled on
// planes parallel to the wall at them, and kernel_average is called with
// z = 0 (the wall plane's own distance).
DepthNodes wall_normal_nodes(double omega, double cutoff, double box_width, int n = 16);

// A uniform horizontal grid: nodes (x0 + i hx, y0 + j hy), i < nx, j < ny,
// values stored at i + nx j.
struct UniformGrid {
  double x0 = 0, y0 = 0, hx = 1, hy = 1;
  int nx = 1, ny = 1;
};

// The kernel average at every node of the grid at height z, from the field
// on the same grid at the heights nodes.z (planes[k] at nodes.z[k]).
std::vector<double> kernel_average(const UniformGrid& grid, const DepthNodes& nodes,
                                   const std::vector<std::vector<double>>& planes, double z,
                                   double omega, double cutoff);

// The kernel average of an axisymmetric continuum field f(r, z) (r from the
// load axis x = y = 0, z the height), on the points of a map at height z that
// form a full structured grid of uniform spacing (the CG grid): f is
// tabulated in r on every depth node (RadialTable, spacing table_step), set
// on the grid and averaged as above. For the analytic references (the
// finite layer), whose field is a Hankel integral per point. nullopt when
// the points are not such a grid.
std::optional<ScalarMap> kernel_average_axisymmetric(const ScalarMap& points, double z,
                                                     const std::function<double(double r, double z)>& field,
                                                     double omega, double cutoff, double z_lo, double z_hi,
                                                     double table_step = 0.05);

// ---- In-plane only (fallback for run directories without the 3-D maps) --

// nullopt when the points do not form a full structured grid.
std::optional<ScalarMap> smooth_in_plane(const ScalarMap& m, double omega);

}  // namespace cvd::compare
