// The 3-D kernel average of a continuum field sampled on planes
// (compare/map_smoothing.hpp), which sets FEM maps beside the DEM's
// coarse-grained ones: against the closed-form coarse-grained Boussinesq over
// the slab 0 < z < H (compare/smoothed.hpp, slab_smoothed_transform), on the
// base plane (where half the kernel lies below the material) and inside; and
// the renormalisation of the truncated kernel on a constant field.
#include <gtest/gtest.h>

#include <cmath>

#include "compare/boussinesq.hpp"
#include "compare/map_smoothing.hpp"
#include "compare/smoothed.hpp"

namespace cvd::compare {
namespace {

UniformGrid square_grid(double half_width, double h) {
  UniformGrid g;
  g.nx = g.ny = static_cast<int>(std::lround(2 * half_width / h)) + 1;
  g.x0 = g.y0 = -half_width;
  g.hx = g.hy = h;
  return g;
}

template <class F>
std::vector<std::vector<double>> planes_of(const UniformGrid& g, const DepthNodes& d, F field) {
  std::vector<std::vector<double>> planes;
  for (double z : d.z) {
    std::vector<double> p;
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) p.push_back(field(g.x0 + i * g.hx, g.y0 + j * g.hy, z));
    planes.push_back(p);
  }
  return planes;
}

double at(const UniformGrid& g, const std::vector<double>& v, double x, double y) {
  const int i = static_cast<int>(std::lround((x - g.x0) / g.hx)), j = static_cast<int>(std::lround((y - g.y0) / g.hy));
  return v[static_cast<std::size_t>(i) + static_cast<std::size_t>(g.nx) * j];
}

// A point force F at height H above the base: sigma_zz of Boussinesq in
// 0 < z < H, averaged with a wide cutoff (c = 5, the truncation is then
// below 1e-10) equals the closed form with the slab, on the base and above.
TEST(KernelAverage, MatchesTheClosedFormCoarseGrainedBoussinesqOverTheSlab) {
  const double H = 8.0, w = 1.0, c = 5.0, F = 1.0;
  const UniformGrid g = square_grid(8.5, 0.25);
  const HalfSpace h{F, 0.3, 1.0};
  SmoothedBoussinesq closed{F, 0.3, w, H};
  for (double z : {0.0, 1.0}) {  // the sphere stays 2 d clear of the load point
    SCOPED_TRACE(z);
    const DepthNodes d = kernel_depth_nodes(z, w, c, 0.0, H, 24);
    const auto avg = kernel_average(g, d, planes_of(g, d, [&](double x, double y, double zz) {
                                      return boussinesq_stress(h, x, y, H - zz).zz;
                                    }), z, w, c);
    const double peak = smoothed_szz(closed, 0, H - z);
    for (double r : {0.0, 1.5, 3.0}) {
      const double expect = smoothed_szz(closed, r, H - z);
      EXPECT_NEAR(at(g, avg, r, 0), expect, 1e-6 * peak) << "r " << r;
      EXPECT_NEAR(at(g, avg, 0, r), expect, 1e-6 * peak) << "r " << r;
    }
    // Not the point field: the kernel changes the base value by several per cent.
    EXPECT_GT(std::abs(at(g, avg, 0, 0) / boussinesq_stress(h, 0, 0, H - z).zz - 1), 0.02);
  }
  // The production rule (16 nodes) is as good at the 1e-4 level.
  const DepthNodes d16 = kernel_depth_nodes(0.0, w, c, 0.0, H);
  EXPECT_EQ(d16.z.size(), 16u);
  const auto avg16 = kernel_average(g, d16, planes_of(g, d16, [&](double x, double y, double zz) {
                                      return boussinesq_stress(h, x, y, H - zz).zz;
                                    }), 0.0, w, c);
  EXPECT_NEAR(at(g, avg16, 0, 0), smoothed_szz(closed, 0, H), 1e-4 * smoothed_szz(closed, 0, H));
}

// With the DEM's cutoff c = 3 the kernel is renormalised over its whole
// sphere: a constant field averages to 1 inside, to 1/2 on the base plane
// (the lower half sees no material), and to 1/8 in a base corner of the
// box (a quarter of the plane, half the depth: the grid ends at the walls).
TEST(KernelAverage, TruncatedKernelIsRenormalisedOverTheWholeSphere) {
  const double w = 1.0, c = 3.0, H = 20.0;
  const UniformGrid g = square_grid(6.0, 0.1);
  for (auto [z, expect_centre] : {std::pair{10.0, 1.0}, std::pair{0.0, 0.5}}) {
    const DepthNodes d = kernel_depth_nodes(z, w, c, 0.0, H);
    const auto avg = kernel_average(g, d, planes_of(g, d, [](double, double, double) { return 1.0; }), z, w, c);
    EXPECT_NEAR(at(g, avg, 0, 0), expect_centre, 2e-4) << z;
    if (z == 0.0) {
      EXPECT_NEAR(at(g, avg, -6, -6), 0.125, 2e-3);
    }
  }
  // A sphere entirely outside the material: no nodes, nothing averaged.
  EXPECT_TRUE(kernel_depth_nodes(-5.0, w, c, 0.0, H).z.empty());
}

}  // namespace
}  // namespace cvd::compare
