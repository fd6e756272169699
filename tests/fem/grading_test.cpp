// The mesh grading rule shared by the deal.II generator and meshes/box.geo.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <numeric>
#include <sstream>

#include "fem/gmsh_mesh.hpp"
#include "fem/grading.hpp"

namespace cvd::fem {
namespace {

TEST(Grading, StepsFillTheSideAndGrowAwayFromTheAxis) {
  const double L = 39.89, h0 = 0.25, h1 = 2.0, w = 0.75;
  const auto s = graded_side_steps(L, h0, h1, w);
  EXPECT_NEAR(std::accumulate(s.begin(), s.end(), 0.0), L, 1e-12);
  const std::size_t mid = s.size() / 2;
  ASSERT_EQ(s.size() % 2, 0u);  // a node on the axis
  for (std::size_t k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(s[mid + k], h0);  // fine zone
  for (std::size_t k = mid + 1; k + 1 < s.size(); ++k) {
    EXPECT_GE(s[k], s[k - 1] - 1e-12);
    EXPECT_LE(s[k], grading_ratio * s[k - 1] + 1e-12);
  }
  EXPECT_LE(s.back(), 1.5 * h1 + 1e-12);
  const auto z = graded_height_steps(9.69, h0, h1, w);
  EXPECT_NEAR(std::accumulate(z.begin(), z.end(), 0.0), 9.69, 1e-12);
  EXPECT_DOUBLE_EQ(z.back(), h0);  // finest under the top
}

// gmsh's box.geo follows the same rule: its node x coordinates on the base
// edge y = -Ly/2, z = 0 are the cumulative sums of graded_side_steps, and
// its z coordinates on a vertical edge those of graded_height_steps.
TEST(Grading, GmshBoxHasTheSameNodes) {
  const std::string msh = ::testing::TempDir() + "/grading_box.msh";
  GmshBoxParameters p;
  p.lx = 7.3; p.ly = 5.1; p.height = 3.2;
  p.load_element_size = 0.3; p.element_size = 1.1; p.fine_zone = 0.6;
  run_gmsh_box(CVD_GMSH, std::string(CVD_SOURCE_DIR) + "/meshes/box.geo", p, msh);
  std::ifstream in(msh);
  std::string line;
  while (std::getline(in, line) && line != "$Nodes") {}
  std::getline(in, line);
  const int n = std::stoi(line);
  std::vector<double> xs, zs;
  for (int k = 0; k < n; ++k) {
    std::getline(in, line);
    std::istringstream ss(line);
    int id; double x, y, z;
    ss >> id >> x >> y >> z;
    if (std::abs(y + p.ly / 2) < 1e-9 && std::abs(z) < 1e-9) xs.push_back(x);
    if (std::abs(y + p.ly / 2) < 1e-9 && std::abs(x + p.lx / 2) < 1e-9) zs.push_back(z);
  }
  std::sort(xs.begin(), xs.end());
  std::sort(zs.begin(), zs.end());
  // Vertically: capped at H/12 (here 0.267 < element_size 1.1; the fine
  // zone under the top keeps load_element_size 0.3).
  const auto sz = graded_height_steps(p.height, p.load_element_size,
                                      vertical_element_size(p.element_size, p.height), p.fine_zone);
  ASSERT_EQ(zs.size(), sz.size() + 1);
  double z = 0;
  for (std::size_t k = 0; k < sz.size(); ++k) {
    EXPECT_NEAR(zs[k], z, 1e-6);
    EXPECT_LE(sz[k], 1.5 * std::max(p.load_element_size, p.height / 12) + 1e-12);
    z += sz[k];
  }
  const auto s = graded_side_steps(p.lx, p.load_element_size, p.element_size, p.fine_zone);
  ASSERT_EQ(xs.size(), s.size() + 1);
  double x = -p.lx / 2;
  for (std::size_t k = 0; k < s.size(); ++k) {
    EXPECT_NEAR(xs[k], x, 1e-6);
    x += s[k];
  }
}

}  // namespace
}  // namespace cvd::fem
