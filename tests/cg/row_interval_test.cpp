// The rows' capsule interval (dem/cg/row_interval.hpp) against the distance
// from each row point to the segment, computed point by point (projection
// clamped to the segment): every point within the cutoff lies in the
// interval, and the interval holds no point clearly outside it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "dem/cg/row_interval.hpp"

namespace cvd::cg {
namespace {

double distance2_to_segment(const Vec3& p, const Vec3& e) {
  const double ee = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
  const double t = ee > 0 ? std::clamp((p[0] * e[0] + p[1] * e[1] + p[2] * e[2]) / ee, 0.0, 1.0) : 0.0;
  const Vec3 d{p[0] - t * e[0], p[1] - t * e[1], p[2] - t * e[2]};
  return d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
}

struct Counts {
  long inside = 0, missed = 0, extra = 0;
};

// Rows q + i a, i in [-n, n], against the capsule about e of radius c.
void check_row(const Vec3& q, const Vec3& a, const Vec3& e, double c, int n, Counts& counts) {
  const CapsuleRows capsule(a, e, c);
  double lo = -n, hi = n;
  const bool any = capsule.clip(q, lo, hi);
  const int ilo = any ? static_cast<int>(std::ceil(lo)) : 1, ihi = any ? static_cast<int>(std::floor(hi)) : 0;
  for (int i = -n; i <= n; ++i) {
    const Vec3 p{q[0] + i * a[0], q[1] + i * a[1], q[2] + i * a[2]};
    const double d2 = distance2_to_segment(p, e);
    const bool in_interval = i >= ilo && i <= ihi;
    if (d2 < c * c) {
      ++counts.inside;
      if (!in_interval) ++counts.missed;
    } else if (in_interval && d2 > c * c * (1 + 1e-6)) {
      ++counts.extra;
    }
  }
}

TEST(CapsuleRows, HoldExactlyThePointsWithinTheCutoff) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Counts counts;
  for (int trial = 0; trial < 4000; ++trial) {
    const double c = 0.5 + 3 * (u(rng) + 1), len = trial % 7 == 0 ? 0.0 : std::pow(10.0, 1.5 * u(rng));
    Vec3 e{u(rng), u(rng), u(rng)};
    const double ne = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    for (auto& x : e) x *= len / ne;
    Vec3 a{u(rng), u(rng), u(rng)};
    // Rows along the segment and across it, besides random ones.
    if (trial % 11 == 1) a = e;
    if (trial % 13 == 2) a = {e[1], -e[0], 0.0};
    const double na = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    if (!(na > 0)) continue;
    const double h = 0.01 + 0.2 * (u(rng) + 1);
    for (auto& x : a) x *= h / na;
    const double span = c + len;
    const Vec3 q{span * u(rng), span * u(rng), span * u(rng)};
    check_row(q, a, e, c, static_cast<int>(3 * span / h) + 2, counts);
  }
  std::printf("[ measured ] %ld points within the cutoff, %ld missed, %ld beyond it kept\n", counts.inside,
              counts.missed, counts.extra);
  EXPECT_GT(counts.inside, 100000);
  EXPECT_EQ(counts.missed, 0);
  EXPECT_EQ(counts.extra, 0);
}

// Closed forms: a row across the cylinder at distance 0.5 from the axis
// (half-chord sqrt(1 - 0.25)), one that passes just outside it, and one
// along the axis (from one end cap to the other). Tolerances allow the
// capsule's widening by 1e-9 of c^2.
TEST(CapsuleRows, RowsAcrossTheCylinderAndAlongTheAxis) {
  const Vec3 e{0, 0, 2}, a{0.1, 0, 0};
  const CapsuleRows capsule(a, e, 1.0);
  double lo = -100, hi = 100;
  ASSERT_TRUE(capsule.clip({0, 0.5, 1}, lo, hi));
  EXPECT_NEAR(lo, -std::sqrt(0.75) / 0.1, 1e-7);
  EXPECT_NEAR(hi, std::sqrt(0.75) / 0.1, 1e-7);
  lo = -100, hi = 100;
  EXPECT_FALSE(capsule.clip({0, 1.01, 1}, lo, hi));
  const CapsuleRows along({0, 0, 0.1}, e, 1.0);
  lo = -100, hi = 100;
  ASSERT_TRUE(along.clip({0, 0, 0}, lo, hi));
  EXPECT_NEAR(lo, -10, 1e-6);
  EXPECT_NEAR(hi, 30, 1e-6);
}

}  // namespace
}  // namespace cvd::cg
