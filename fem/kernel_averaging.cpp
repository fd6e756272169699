#include "fem/kernel_averaging.hpp"

#include <cmath>

#include "compare/map_smoothing.hpp"
#include "compare/kernel_convolution.hpp"

namespace cvd::fem {
namespace {

// Axis a of the box's half-width (x: lx/2, y: ly/2).
double half_width(const BoxSize& box, int a) { return 0.5 * (a == 0 ? box.lx : box.ly); }

// For a side-wall grid: the horizontal axis normal to it (0 for x = +-lx/2, 1 for y = +-ly/2).
int wall_normal_axis(const PlanarGrid& g) { return g.du[0] == 0 && g.dv[0] == 0 ? 0 : 1; }

}  // namespace

GridPlacement placement_of(const PlanarGrid& g, const BoxSize& box) {
  if (g.du[2] == 0 && g.dv[2] == 0 && g.du[1] == 0 && g.dv[0] == 0 && g.du[0] > 0 && g.dv[1] > 0)
    return GridPlacement::horizontal;
  // Vertical: u along x or y, v up.
  const bool x_wall = g.du[0] == 0 && g.dv[0] == 0, y_wall = g.du[1] == 0 && g.dv[1] == 0;
  if ((x_wall || y_wall) && g.du[2] == 0 && g.dv[2] > 0 && g.dv[0] == 0 && g.dv[1] == 0) {
    const int n = wall_normal_axis(g);
    const double h = half_width(box, n);
    if (std::abs(std::abs(g.origin[static_cast<std::size_t>(n)]) - h) <= 1e-9 * h) return GridPlacement::side_wall;
  }
  return GridPlacement::other;
}

std::optional<std::vector<Stress6>> kernel_averaged_stress(const ElasticBox& solver, const PlanarGrid& g,
                                                           const BoxSize& box, double omega, double cutoff,
                                                           PartTimes& times) {
  const GridPlacement where = placement_of(g, box);
  if (where == GridPlacement::other) return std::nullopt;
  // The offset planes: up through the box for a horizontal grid (the depth
  // nodes are heights), into the box for a wall (distances from it).
  compare::DepthNodes nodes;
  Vec3 direction{0, 0, 1};
  double target = 0;  // the grid's own position on the offset axis
  compare::PlaneLattice lattice;
  if (where == GridPlacement::horizontal) {
    target = g.origin[2];
    nodes = compare::kernel_depth_nodes(target, omega, cutoff, 0.0, box.height);
    lattice = {g.du[0], g.dv[1], g.nu, g.nv};
  } else {
    const int n = wall_normal_axis(g), along = 1 - n;
    direction = {0, 0, 0};
    direction[static_cast<std::size_t>(n)] = g.origin[static_cast<std::size_t>(n)] < 0 ? 1.0 : -1.0;
    nodes = compare::wall_normal_nodes(omega, cutoff, 2 * half_width(box, n));
    lattice = {g.du[static_cast<std::size_t>(along)], g.dv[2], g.nu, g.nv};
  }
  const bool root = solver.rank() == 0;
  std::optional<compare::KernelConvolution> sum;
  if (root) sum.emplace(lattice, omega, cutoff, 6);
  for (std::size_t k = 0; k < nodes.z.size(); ++k) {
    PartTimer part;
    PlanarGrid plane = g;
    const double shift = where == GridPlacement::horizontal ? nodes.z[k] - target : nodes.z[k];
    for (std::size_t a = 0; a < 3; ++a) plane.origin[a] += direction[a] * shift;
    const GridSample sample = solver.sample_grid(plane);
    times.add("sampling", part.elapsed());
    if (!root) continue;
    part.restart();
    sum->add_plane(shift, nodes.weight[k], sample.stress.front().data(), 6);
    times.add("averaging", part.elapsed());
  }
  std::vector<Stress6> averaged;
  if (!root) return averaged;
  PartTimer part;
  averaged.resize(static_cast<std::size_t>(g.nu) * static_cast<std::size_t>(g.nv), Stress6{});
  for (int c = 0; c < 6; ++c) {
    const std::vector<double> component = sum->result(c);
    for (std::size_t p = 0; p < averaged.size(); ++p) averaged[p][static_cast<std::size_t>(c)] = component[p];
  }
  times.add("averaging", part.elapsed());
  return averaged;
}

}  // namespace cvd::fem
