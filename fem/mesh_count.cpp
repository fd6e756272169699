#include "fem/mesh_count.hpp"

#include <algorithm>
#include <cmath>

#include "fem/grading.hpp"

namespace cvd::fem {

MeshCellCounts box_mesh_cells(const FemConfig& config, double lx, double ly, double height) {
  // fem/box_problem.cpp and fem/mesh.cpp: the fine-zone size is at most the
  // far size; the vertical cap by vertical_element_size().
  const double h1 = config.element_size, h0 = std::min(config.load_element_size, h1);
  const double hz = vertical_element_size(h1, height, config.vertical_element_size);
  const double w = fine_zone_load_radii * config.load_radius;
  // A side is two mirrored halves; the height one graded run from the top.
  return {2 * graded_half_step_count(lx / 2, h0, h1, w), 2 * graded_half_step_count(ly / 2, h0, h1, w),
          graded_half_step_count(height, h0, hz, w)};
}

double box_mesh_unknowns(const MeshCellCounts& cells, int degree, bool mixed, int global_refinements) {
  const double split = std::pow(2.0, global_refinements);
  const double nx = cells.x * split, ny = cells.y * split, nz = cells.z * split;
  const int p = mixed ? 2 : degree;
  double unknowns = 3 * (p * nx + 1) * (p * ny + 1) * (p * nz + 1);
  if (mixed) unknowns += (nx + 1) * (ny + 1) * (nz + 1);
  return unknowns;
}

}  // namespace cvd::fem
