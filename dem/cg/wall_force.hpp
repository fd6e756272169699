#pragma once
// Force density maps of the walls (docs/model.md §6): what each wall carries,
// from its wall contacts, per unit area of the wall.
//
// Value: the force the wall exerts on the packing per area (3 components);
// its normal part along the inward normal is the compressive wall pressure
// (the base's f_z, comparable with sigma_zz at the base).
//  - binned: each contact's force divided by the area of the node-centred
//    cell holding its contact point (cells at the edges are clipped to the
//    wall), so the sum over cells of value x area is exactly the total force;
//  - smoothed: the same kernel as the stress, in the plane,
//    phi_2(R) = exp(-R^2/w^2) / (pi w^2 (1 - exp(-c^2/w^2))) for R < c,
//    with mirror images across the map's edges so that no force leaks out
//    of the wall: its integral over the wall is also the total force.
#include <array>
#include <vector>

#include "common/vec3.hpp"
#include "dem/cg/grid.hpp"
#include "dem/snapshot.hpp"

namespace cvd::cg {

struct WallMap {
  Grid grid;  // a plane of the wall (base, side_xlo, ...)
  int wall = 0;
  std::vector<Vec3> binned;    // per node, force per area
  std::vector<Vec3> smoothed;  // per node, force per area
  Vec3 total{};                // sum of the wall contact forces on the packing
  std::vector<double> cell_area;  // of each node's bin (for integrals)
};

// The inward unit normal of a wall (dem::Wall order: base, xlo, xhi, ylo, yhi).
Vec3 inward_normal(int wall);

WallMap wall_force_map(const dem::Snapshot& s, int wall, const Grid& plane, double omega, double cutoff,
                       int threads = 0);

// final - initial.
WallMap response(const WallMap& final_state, const WallMap& initial_state);

}  // namespace cvd::cg
