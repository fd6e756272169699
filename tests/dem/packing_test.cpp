// The FCC packing against docs/model.md §2.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/derived.hpp"
#include "dem/packing.hpp"

namespace cvd::dem {
namespace {

DemConfig box(int nx, int ny, int layers) {
  DemConfig c;
  c.box = {nx, ny, layers};
  return c;
}

TEST(Packing, CountsAndReferenceSizes) {
  for (int n : {7, 14}) EXPECT_EQ(fcc_packing(box(n, n, 14)).size(), 28u * n * n);
  EXPECT_EQ(fcc_packing(box(3, 5, 2)).size(), 2u * 3 * 5 * 2);
}

TEST(Packing, TouchesBaseAndWallsWithoutOverlap) {
  const DemConfig c = box(4, 3, 5);
  const Particles p = fcc_packing(c);
  const auto w = box_walls(c);
  double zmin = 1e9, xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9, ztop = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    zmin = std::min(zmin, p.z[i]);
    ztop = std::max(ztop, p.z[i]);
    xmin = std::min(xmin, p.x[i]);
    xmax = std::max(xmax, p.x[i]);
    ymin = std::min(ymin, p.y[i]);
    ymax = std::max(ymax, p.y[i]);
  }
  EXPECT_NEAR(zmin, 0.5, 1e-15);
  EXPECT_NEAR(xmin - w[1].position, 0.5, 1e-14);
  EXPECT_NEAR(w[2].position - xmax, 0.5, 1e-14);
  EXPECT_NEAR(ymin - w[3].position, 0.5, 1e-14);
  EXPECT_NEAR(w[4].position - ymax, 0.5, 1e-14);
  EXPECT_NEAR(ztop, top_centre_height(c.box, c.particle), 1e-14);
  EXPECT_NEAR(w[2].position - w[1].position, box_side(4, c.particle), 1e-14);
  // Nearest neighbours at d, none closer; 12 of them for an interior site.
  double closest = 1e9;
  int interior_neighbours = -1;
  for (std::size_t i = 0; i < p.size(); ++i) {
    int nb = 0;
    for (std::size_t j = 0; j < p.size(); ++j) {
      if (i == j) continue;
      const double r = std::hypot(p.x[i] - p.x[j], p.y[i] - p.y[j], p.z[i] - p.z[j]);
      closest = std::min(closest, r);
      if (r < 1.0 + 1e-9) ++nb;
    }
    if (std::fabs(p.x[i]) < 1 && std::fabs(p.y[i]) < 1 && p.z[i] > 1.5 && p.z[i] < 2.5)
      interior_neighbours = nb;
  }
  EXPECT_NEAR(closest, 1.0, 1e-12);
  EXPECT_EQ(interior_neighbours, 12);
}

TEST(Packing, LoadGoesOnTheTwoTouchingTopParticlesNearestTheAxis) {
  const DemConfig c = box(7, 7, 14);
  const Particles p = fcc_packing(c);
  const auto idx = loaded_particles(c.box, 2);
  ASSERT_EQ(idx.size(), 2u);
  for (long i : idx) {
    EXPECT_EQ(layer_from_top(c, i), 1);
    EXPECT_NEAR(std::hypot(p.x[i], p.y[i]), 0.5, 1e-12);
  }
  EXPECT_NEAR(std::hypot(p.x[idx[0]] - p.x[idx[1]], p.y[idx[0]] - p.y[idx[1]]), 1.0, 1e-12);
  EXPECT_EQ(loaded_particles(c.box, 1).size(), 1u);
}

}  // namespace
}  // namespace cvd::dem
