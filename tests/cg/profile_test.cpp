// The measures of the omega sweep on maps with known answers: a Gaussian
// exp(-r^2/s^2) has peak 1 and full width at half maximum 2 s sqrt(ln 2);
// a ring (maximum off the axis) has its width from the outer crossing.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/cg/profile.hpp"

namespace cvd::cg {
namespace {

TEST(Profile, GaussianPeakAndWidth) {
  const Grid g = horizontal_plane("base", 0.0, 20.09, 20.09, 0.1);
  for (double s : {0.7, 1.5, 3.0}) {
    std::vector<double> v(g.size());
    std::size_t k = 0;
    for (int j = 0; j < g.nv; ++j)
      for (int i = 0; i < g.nu; ++i, ++k) {
        const Vec3 p = g.point(i, j);
        v[k] = std::exp(-(p[0] * p[0] + p[1] * p[1]) / (s * s));
      }
    const RadialProfile prof = radial_profile(g, v, 0.1);
    // The first bin's mean radius (0.07 d here: the 20.09 d base at 0.1 d has
    // no node on the axis) sets the peak of the profile.
    EXPECT_NEAR(profile_peak(prof), std::exp(-prof.r[0] * prof.r[0] / (s * s)), 1e-3);
    EXPECT_GT(profile_peak(prof), 0.98);
    // Linear interpolation between bin means: within a few per cent of a bin.
    EXPECT_NEAR(full_width_half_max(prof), 2 * s * std::sqrt(std::log(2.0)), 0.02) << "s = " << s;
  }
}

TEST(Profile, RingUsesTheOuterCrossingAndFlatMapsHaveNoWidth) {
  const Grid g = horizontal_plane("base", 0.0, 20.09, 20.09, 0.1);
  std::vector<double> ring(g.size()), flat(g.size(), 1.0);
  std::size_t k = 0;
  for (int j = 0; j < g.nv; ++j)
    for (int i = 0; i < g.nu; ++i, ++k) {
      const Vec3 p = g.point(i, j);
      const double r = std::hypot(p[0], p[1]);
      ring[k] = std::exp(-(r - 3.0) * (r - 3.0));
    }
  // Outer half-maximum radius 3 + sqrt(ln 2).
  EXPECT_NEAR(full_width_half_max(radial_profile(g, ring, 0.1)), 2 * (3.0 + std::sqrt(std::log(2.0))), 0.03);
  EXPECT_EQ(full_width_half_max(radial_profile(g, flat, 0.1)), 0.0);
}

}  // namespace
}  // namespace cvd::cg
