#pragma once
// The named sampling grids shared by the coarse-graining and the FEM, so
// that both evaluate stress at exactly the same points (docs/model.md §6, §8).
// Nodes are vertex-centred: a side of length L at spacing h holds
// n = max(1, round(L/h)) intervals of L/n, both ends included.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "common/vec3.hpp"
#include "dem/cg/config.hpp"
#include "dem/config.hpp"

namespace cvd::cg {

// A structured planar grid: node (i, j) = origin + i du + j dv, stored at i + nu j.
struct Grid {
  std::string name;  // base, layer_K, z_H, side_xlo, side_xhi, side_ylo, side_yhi, slice_y0
  Vec3 origin{};
  Vec3 du{}, dv{};
  int nu = 1, nv = 1;

  std::size_t size() const { return static_cast<std::size_t>(nu) * static_cast<std::size_t>(nv); }
  Vec3 point(int i, int j) const;
  std::vector<Vec3> points() const;
};

// Intervals on a side of `length` at `spacing`, max(1, round(L/h)), in
// double precision (so that an estimate never overflows). A grid refuses
// more than max_grid_intervals on a side (std::length_error).
double grid_intervals(double length, double spacing);
inline constexpr int max_grid_intervals = 1 << 30;

// The horizontal plane at height z over the whole base.
Grid horizontal_plane(const std::string& name, double z, double lx, double ly, double spacing);

// The vertical plane x = x0 (axes y, z) or y = y0 (axes x, z), from the base to z_top.
Grid plane_at_x(const std::string& name, double x0, double ly, double z_top, double spacing);
Grid plane_at_y(const std::string& name, double y0, double lx, double z_top, double spacing);

// Height of "layer k from the top" (layer 1 is the top layer).
double layer_height(int k, const dem::DemConfig& dem);

// Every grid the scene asks for, in a fixed order: base, layers, heights,
// side walls, central slice. Vertical grids run from the base to the load
// point height (the top particle centres), the extent shared with the FEM box.
std::vector<Grid> requested_grids(const CgConfig& cg, const dem::DemConfig& dem);

}  // namespace cvd::cg
