// The FFT form of the CG kernel average (fem/kernel_convolution.hpp) against
// the direct sum over the sphere's taps (compare::kernel_average, a second
// implementation of the same definition), on random fields with the
// comparison's kernel (w = 1 d, c = 3) and a base grid, a grid inside the
// material and a side wall's normal nodes; and where a grid lies in the box
// (fem/kernel_averaging.hpp, placement_of).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "compare/map_smoothing.hpp"
#include "fem/kernel_averaging.hpp"
#include "fem/kernel_convolution.hpp"

namespace cvd::fem {
namespace {

struct Case {
  int nx, ny;
  double hx, hy;
  compare::DepthNodes nodes;
  double z;  // the target plane's position on the depth axis
};

// Max |FFT - direct| over max |direct|, over `components` random fields.
double fft_against_direct(const Case& c, int components, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const std::size_t n = static_cast<std::size_t>(c.nx) * static_cast<std::size_t>(c.ny);
  // planes[k][p * components + comp]
  std::vector<std::vector<double>> planes(c.nodes.z.size(), std::vector<double>(n * components));
  for (auto& p : planes)
    for (double& v : p) v = u(rng) + 0.5;
  KernelConvolution fft({c.hx, c.hy, c.nx, c.ny}, 1.0, 3.0, components);
  for (std::size_t k = 0; k < planes.size(); ++k)
    fft.add_plane(c.nodes.z[k] - c.z, c.nodes.weight[k], planes[k].data(), static_cast<std::size_t>(components));
  const compare::UniformGrid g{0, 0, c.hx, c.hy, c.nx, c.ny};
  double worst = 0;
  for (int comp = 0; comp < components; ++comp) {
    std::vector<std::vector<double>> scalar(planes.size(), std::vector<double>(n));
    for (std::size_t k = 0; k < planes.size(); ++k)
      for (std::size_t p = 0; p < n; ++p) scalar[k][p] = planes[k][p * components + comp];
    const std::vector<double> direct = compare::kernel_average(g, c.nodes, scalar, c.z, 1.0, 3.0);
    const std::vector<double> fast = fft.result(comp);
    double scale = 0, diff = 0;
    for (std::size_t p = 0; p < n; ++p) {
      scale = std::max(scale, std::abs(direct[p]));
      diff = std::max(diff, std::abs(fast[p] - direct[p]));
    }
    EXPECT_GT(scale, 0.1);
    worst = std::max(worst, diff / scale);
  }
  return worst;
}

TEST(KernelConvolution, BasePlaneMatchesTheDirectSum) {
  // The base of a 6 d x 5 d box at the CG spacing 0.1 d (the sphere reaches
  // past the grid on every side), the kernel's depth cut at z = 0.
  const Case c{61, 51, 0.1, 0.1, compare::kernel_depth_nodes(0.0, 1.0, 3.0, 0.0, 4.0), 0.0};
  EXPECT_LE(fft_against_direct(c, 3, 1), 1e-12);
}

TEST(KernelConvolution, UnequalSpacingInsideTheMaterialMatchesTheDirectSum) {
  const Case c{40, 73, 0.17, 0.09, compare::kernel_depth_nodes(1.3, 1.0, 3.0, 0.0, 2.0), 1.3};
  EXPECT_LE(fft_against_direct(c, 2, 2), 1e-12);
}

TEST(KernelConvolution, WallNodesMatchTheDirectSum) {
  const Case c{35, 20, 0.2, 0.15, compare::wall_normal_nodes(1.0, 3.0, 2.5), 0.0};
  EXPECT_LE(fft_against_direct(c, 1, 3), 1e-12);
}

// The renormalised kernel integrates to one: a constant field far from the
// grid's edges, the sphere wholly inside the material, averages to itself
// (to the trapezoid sums' error at h = 0.1 w).
TEST(KernelConvolution, ConstantFieldInsideAveragesToItself) {
  const int n = 81;  // 8 d wide
  const compare::DepthNodes nodes = compare::kernel_depth_nodes(4.0, 1.0, 3.0, 0.0, 8.0);
  KernelConvolution fft({0.1, 0.1, n, n}, 1.0, 3.0, 1);
  const std::vector<double> ones(static_cast<std::size_t>(n) * n, 2.5);
  for (std::size_t k = 0; k < nodes.z.size(); ++k) fft.add_plane(nodes.z[k] - 4.0, nodes.weight[k], ones.data(), 1);
  const std::vector<double> avg = fft.result(0);
  EXPECT_NEAR(avg[40 + 81 * 40], 2.5, 2.5e-3);
  EXPECT_GE(fft.padded_nx(), n + 30);
}

TEST(KernelConvolution, FftFriendlySizes) {
  EXPECT_EQ(fft_friendly_size(1), 1);
  EXPECT_EQ(fft_friendly_size(11), 12);
  EXPECT_EQ(fft_friendly_size(1024), 1024);
  EXPECT_EQ(fft_friendly_size(1025), 1029);  // 3 * 7^3
}

TEST(KernelAveraging, PlacementOfTheCgGrids) {
  const BoxSize box{10, 8, 5};
  EXPECT_EQ(placement_of({{-5, -4, 0}, {0.1, 0, 0}, {0, 0.1, 0}, 101, 81}, box), GridPlacement::horizontal);
  EXPECT_EQ(placement_of({{-5, -4, 0}, {0, 0.1, 0}, {0, 0, 0.1}, 81, 51}, box), GridPlacement::side_wall);
  EXPECT_EQ(placement_of({{-5, 4, 0}, {0.1, 0, 0}, {0, 0, 0.1}, 101, 51}, box), GridPlacement::side_wall);
  // The central slice y = 0 is vertical but inside the box.
  EXPECT_EQ(placement_of({{-5, 0, 0}, {0.1, 0, 0}, {0, 0, 0.1}, 101, 51}, box), GridPlacement::other);
}

}  // namespace
}  // namespace cvd::fem
