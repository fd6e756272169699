#include "dem/cg/grid.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "dem/derived.hpp"

namespace cvd::cg {
namespace {

int intervals(double length, double spacing) {
  const double n = grid_intervals(length, spacing);
  if (!(n <= max_grid_intervals))
    throw std::length_error(fmt::format("cg.spacing = {:g} puts {:.4g} intervals on a side of {:g} d, more than "
                                        "the {} a grid can hold", spacing, n, length, max_grid_intervals));
  return static_cast<int>(n);
}

std::string height_name(double z) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "z_%g", z);
  return buf;
}

}  // namespace

double grid_intervals(double length, double spacing) { return std::max(1.0, std::round(length / spacing)); }

Vec3 Grid::point(int i, int j) const {
  return {origin[0] + i * du[0] + j * dv[0], origin[1] + i * du[1] + j * dv[1],
          origin[2] + i * du[2] + j * dv[2]};
}

std::vector<Vec3> Grid::points() const {
  std::vector<Vec3> p;
  p.reserve(size());
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) p.push_back(point(i, j));
  return p;
}

Grid horizontal_plane(const std::string& name, double z, double lx, double ly, double spacing) {
  const int nx = intervals(lx, spacing), ny = intervals(ly, spacing);
  return Grid{name, {-0.5 * lx, -0.5 * ly, z}, {lx / nx, 0, 0}, {0, ly / ny, 0}, nx + 1, ny + 1};
}

Grid plane_at_x(const std::string& name, double x0, double ly, double z_top, double spacing) {
  const int ny = intervals(ly, spacing), nz = intervals(z_top, spacing);
  return Grid{name, {x0, -0.5 * ly, 0}, {0, ly / ny, 0}, {0, 0, z_top / nz}, ny + 1, nz + 1};
}

Grid plane_at_y(const std::string& name, double y0, double lx, double z_top, double spacing) {
  const int nx = intervals(lx, spacing), nz = intervals(z_top, spacing);
  return Grid{name, {-0.5 * lx, y0, 0}, {lx / nx, 0, 0}, {0, 0, z_top / nz}, nx + 1, nz + 1};
}

double layer_height(int k, const dem::DemConfig& dem) {
  return dem::top_centre_height(dem.box, dem.particle) -
         (k - 1) * 0.5 * dem::lattice_constant(dem.particle);
}

std::vector<Grid> requested_grids(const CgConfig& cg, const dem::DemConfig& dem) {
  const auto d = dem::derive(dem);
  const double h = cg.spacing;
  std::vector<Grid> grids;
  if (cg.base) grids.push_back(horizontal_plane("base", 0.0, d.lx, d.ly, h));
  for (int k : cg.layers)
    grids.push_back(horizontal_plane("layer_" + std::to_string(k), layer_height(k, dem), d.lx, d.ly, h));
  for (double z : cg.heights) grids.push_back(horizontal_plane(height_name(z), z, d.lx, d.ly, h));
  if (cg.side_walls) {
    grids.push_back(plane_at_x("side_xlo", -0.5 * d.lx, d.ly, d.top_height, h));
    grids.push_back(plane_at_x("side_xhi", 0.5 * d.lx, d.ly, d.top_height, h));
    grids.push_back(plane_at_y("side_ylo", -0.5 * d.ly, d.lx, d.top_height, h));
    grids.push_back(plane_at_y("side_yhi", 0.5 * d.ly, d.lx, d.top_height, h));
  }
  if (cg.central_slice) grids.push_back(plane_at_y("slice_y0", 0.0, d.lx, d.top_height, h));
  return grids;
}

}  // namespace cvd::cg
