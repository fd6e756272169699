#pragma once
// The CG kernel average of the FEM stress (docs/model.md §6, §8): the
// like-with-like partner of the DEM's coarse-grained map. The DEM's field at
// x is the integral of phi_c(x - y) sigma(y) over the packing, with the
// truncated kernel of dem/cg/kernel.hpp renormalised once over the whole
// sphere, so the part of the sphere outside the material sees nothing. The
// FEM stress gets the same integral over the box: sampled on the planes
// parallel to the grid at Gauss-Legendre offsets through the part of the
// kernel's depth inside the box (compare::kernel_depth_nodes), summed in the
// plane with trapezoid weights over the grid nodes inside the sphere
// (compare/kernel_convolution.hpp, by FFT).
//
// Two placements have a defined average: a horizontal plane grid (the base,
// a layer, a height), averaged through 0 <= z <= H; and a grid on a side
// wall (x = +-lx/2 or y = +-ly/2), averaged over distances into the box
// (compare::wall_normal_nodes), its own grid ending at the base and the top.
#include <optional>
#include <vector>

#include "fem/elastic_box.hpp"

namespace cvd::fem {

enum class GridPlacement { horizontal, side_wall, other };

// Where a grid lies in the box: horizontal (axes x and y), on a side wall
// (axes along the wall and z, in the wall's plane), or anywhere else.
GridPlacement placement_of(const PlanarGrid& grid, const BoxSize& box);

// Collective (every rank samples); the averaged stress at every grid node on
// rank 0, empty elsewhere; nullopt on every rank for a grid of placement
// `other`. Adds its seconds to `times` as "sampling" (the FE field on the
// offset planes) and "averaging" (the kernel sums). Throws SolverFailure when an
// offset plane leaves the box.
std::optional<std::vector<Stress6>> kernel_averaged_stress(const ElasticBox& solver, const PlanarGrid& grid,
                                                           const BoxSize& box, double omega, double cutoff,
                                                           PartTimes& times);

}  // namespace cvd::fem
