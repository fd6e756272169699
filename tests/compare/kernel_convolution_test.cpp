// The FFT form of the CG kernel average (compare/kernel_convolution.hpp,
// behind compare::kernel_average and the FEM's stress averages) against the
// direct sum over the sphere's taps, written out here as a second
// implementation of the same definition (docs/model.md §6), on random fields
// with the comparison's kernel (w = 1 d, c = 3) and a base grid, a grid
// inside the material and a side wall's normal nodes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "compare/kernel_convolution.hpp"
#include "compare/map_smoothing.hpp"
#include "dem/cg/gaussian_kernel.hpp"

namespace cvd::compare {
namespace {

// The direct sum: in row dj the taps |di| <= m(dj) strictly inside the
// sphere carry norm_3d exp(-(t^2 + (di hx)^2 + (dj hy)^2)/w^2), with the
// trapezoid's half weights on the grid's edge rows and columns.
std::vector<double> direct_kernel_average(const UniformGrid& g, const DepthNodes& nodes,
                                          const std::vector<std::vector<double>>& planes, double z, double w,
                                          double c) {
  const std::size_t n = static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny);
  const double radius = c * w;
  const double norm = cg::gaussian::norm_3d(w, c);
  // Trapezoid weights: half on the wall rows and columns.
  auto edge = [](int i, int m) { return (i == 0 || i == m - 1) && m > 1 ? 0.5 : 1.0; };
  std::vector<double> out(n, 0.0), weighted(n);
  for (std::size_t k = 0; k < planes.size(); ++k) {
    const double t = nodes.z[k] - z;
    const double rho2 = radius * radius - t * t;
    if (rho2 <= 0) continue;
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t a = static_cast<std::size_t>(i) + static_cast<std::size_t>(g.nx) * j;
        weighted[a] = planes[k][a] * edge(i, g.nx) * edge(j, g.ny);
      }
    // The in-plane disc of this depth, row by row: in row dj the taps
    // |di| <= m(dj) carry exp(-(di hx)^2/w^2) exp(-(dj hy)^2/w^2).
    const double depth_factor = nodes.weight[k] * g.hx * g.hy * norm * std::exp(-t * t / (w * w));
    const int mj = static_cast<int>(std::floor(std::sqrt(rho2) / g.hy));
    std::vector<double> row;
    for (int dj = -mj; dj <= mj; ++dj) {
      const double left = rho2 - dj * g.hy * dj * g.hy;
      if (left <= 0) continue;
      int mi = static_cast<int>(std::floor(std::sqrt(left) / g.hx));
      while (mi >= 0 && mi * g.hx * mi * g.hx >= left) --mi;  // strictly inside the sphere
      if (mi < 0) continue;
      const double row_factor = depth_factor * std::exp(-dj * g.hy * dj * g.hy / (w * w));
      row.assign(static_cast<std::size_t>(2 * mi + 1), 0.0);
      for (int di = -mi; di <= mi; ++di)
        row[static_cast<std::size_t>(di + mi)] = row_factor * std::exp(-di * g.hx * di * g.hx / (w * w));
      for (int j = std::max(0, -dj); j < std::min(g.ny, g.ny - dj); ++j) {
        const double* src = &weighted[static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(j + dj)];
        double* dst = &out[static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(j)];
        for (int i = 0; i < g.nx; ++i) {
          const int lo = std::max(-mi, -i), hi = std::min(mi, g.nx - 1 - i);
          double sum = 0;
          for (int di = lo; di <= hi; ++di) sum += row[static_cast<std::size_t>(di + mi)] * src[i + di];
          dst[i] += sum;
        }
      }
    }
  }
  return out;
}


struct Case {
  int nx, ny;
  double hx, hy;
  DepthNodes nodes;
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
  const UniformGrid g{0, 0, c.hx, c.hy, c.nx, c.ny};
  double worst = 0;
  for (int comp = 0; comp < components; ++comp) {
    std::vector<std::vector<double>> scalar(planes.size(), std::vector<double>(n));
    for (std::size_t k = 0; k < planes.size(); ++k)
      for (std::size_t p = 0; p < n; ++p) scalar[k][p] = planes[k][p * components + comp];
    const std::vector<double> direct = direct_kernel_average(g, c.nodes, scalar, c.z, 1.0, 3.0);
    // compare::kernel_average is the FFT form too.
    const std::vector<double> through_average = kernel_average(g, c.nodes, scalar, c.z, 1.0, 3.0);
    const std::vector<double> fast = fft.result(comp);
    double scale = 0, diff = 0;
    for (std::size_t p = 0; p < n; ++p) {
      scale = std::max(scale, std::abs(direct[p]));
      diff = std::max({diff, std::abs(fast[p] - direct[p]), std::abs(through_average[p] - direct[p])});
    }
    EXPECT_GT(scale, 0.1);
    worst = std::max(worst, diff / scale);
  }
  return worst;
}

TEST(KernelConvolution, BasePlaneMatchesTheDirectSum) {
  // The base of a 6 d x 5 d box at the CG spacing 0.1 d (the sphere reaches
  // past the grid on every side), the kernel's depth cut at z = 0.
  const Case c{61, 51, 0.1, 0.1, kernel_depth_nodes(0.0, 1.0, 3.0, 0.0, 4.0), 0.0};
  EXPECT_LE(fft_against_direct(c, 3, 1), 1e-12);
}

TEST(KernelConvolution, UnequalSpacingInsideTheMaterialMatchesTheDirectSum) {
  const Case c{40, 73, 0.17, 0.09, kernel_depth_nodes(1.3, 1.0, 3.0, 0.0, 2.0), 1.3};
  EXPECT_LE(fft_against_direct(c, 2, 2), 1e-12);
}

TEST(KernelConvolution, WallNodesMatchTheDirectSum) {
  const Case c{35, 20, 0.2, 0.15, wall_normal_nodes(1.0, 3.0, 2.5), 0.0};
  EXPECT_LE(fft_against_direct(c, 1, 3), 1e-12);
}

// The renormalised kernel integrates to one: a constant field far from the
// grid's edges, the sphere wholly inside the material, averages to itself
// (to the trapezoid sums' error at h = 0.1 w).
TEST(KernelConvolution, ConstantFieldInsideAveragesToItself) {
  const int n = 81;  // 8 d wide
  const DepthNodes nodes = kernel_depth_nodes(4.0, 1.0, 3.0, 0.0, 8.0);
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

}  // namespace
}  // namespace cvd::compare
