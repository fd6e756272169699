// Sampling grids shared by the coarse-graining and the FEM.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/cg/grid.hpp"
#include "dem/derived.hpp"

using namespace cvd;

TEST(SamplingGrid, BasePlaneCoversTheBaseWithVertexNodes) {
  dem::DemConfig dem;  // 7 x 7 lattice constants: 10.1924 d
  cg::CgConfig cg;
  const auto grids = cg::requested_grids(cg, dem);
  ASSERT_EQ(grids.size(), 2u);  // base and central slice by default
  const auto& base = grids[0];
  EXPECT_EQ(base.name, "base");
  const double lx = dem::derive(dem).lx;
  EXPECT_EQ(base.nu, static_cast<int>(std::lround(lx / 0.1)) + 1);
  const auto first = base.point(0, 0), last = base.point(base.nu - 1, base.nv - 1);
  EXPECT_NEAR(first[0], -lx / 2, 1e-12);
  EXPECT_NEAR(last[0], lx / 2, 1e-12);
  EXPECT_NEAR(last[1], lx / 2, 1e-12);
  EXPECT_EQ(first[2], 0.0);
  EXPECT_EQ(base.points().size(), base.size());
}

TEST(SamplingGrid, LayersCountFromTheTopAndSlicesStopAtTheLoadPoint) {
  dem::DemConfig dem;
  cg::CgConfig cg;
  cg.base = false;
  cg.layers = {1, 3};
  cg.side_walls = true;
  const auto grids = cg::requested_grids(cg, dem);
  ASSERT_EQ(grids.size(), 7u);
  EXPECT_EQ(grids[0].name, "layer_1");
  EXPECT_NEAR(grids[0].origin[2], 9.69239, 1e-5);             // top centres
  EXPECT_NEAR(grids[1].origin[2], 9.69239 - std::sqrt(2.0), 1e-5);  // two half-lattice steps down
  EXPECT_EQ(grids[2].name, "side_xlo");
  EXPECT_EQ(grids[6].name, "slice_y0");
  const auto top = grids[6].point(0, grids[6].nv - 1);
  EXPECT_NEAR(top[2], dem::derive(dem).top_height, 1e-12);
  EXPECT_EQ(top[1], 0.0);
}

TEST(SamplingGrid, ASpacingTooFineForAGridIsRefusedNotWrapped) {
  // L/h beyond what a grid's int counts hold used to overflow std::lround
  // (or wrap in the cast to int) into a small grid: 2 x 2 at h = 1e-21,
  // 41 x 41 at h = 1.0560112687973973e-09.
  dem::DemConfig dem;
  cg::CgConfig cg;
  for (double h : {1e-21, 1.0560112687973973e-09, 1e-9}) {
    cg.spacing = h;
    EXPECT_THROW(cg::requested_grids(cg, dem), std::length_error) << h;
  }
  cg.spacing = 1e-6;  // 1e7 intervals a side: a (huge) grid, described exactly
  const auto grids = cg::requested_grids(cg, dem);
  EXPECT_EQ(grids[0].nu, static_cast<int>(std::lround(dem::derive(dem).lx / 1e-6)) + 1);
  EXPECT_DOUBLE_EQ(cg::grid_intervals(1.0, 1e-300), 1e300);
}
