// Anisotropy of a map (docs/comparison.md "Anisotropy"): the four-fold
// amplitude against the closed form of f = g(r) (1 + a cos 4 theta), the
// shape class of four-fold, isotropic and ringed maps, and the profiles
// along the axes and the diagonals against g(r) (1 +- a).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "compare/anisotropy.hpp"

namespace cvd::compare {
namespace {

const double pi = std::acos(-1.0);

// The comparison's default base grid: spacing 0.1 d over the demo box (10.19 d).
// As dem/cg/grid.cpp lays a horizontal plane: round(L / 0.1) intervals
// spanning the box side L, symmetric about the axes.
ScalarMap grid_map(const std::function<double(double, double)>& f, double side = 10.19, double spacing = 0.1) {
  ScalarMap m;
  const int n = static_cast<int>(std::lround(side / spacing));
  const double h = side / n;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = -0.5 * side + i * h, y = -0.5 * side + j * h;
      m.x.push_back(x);
      m.y.push_back(y);
      m.value.push_back(f(x, y));
    }
  return m;
}

double ring(double r) { return std::exp(-(r - 2.5) * (r - 2.5)) + 0.1; }  // largest at r = 2.5 d
double peak(double r) { return std::exp(-r * r / 4); }                     // largest on the axis

ScalarMap modulated(double (*g)(double), double a, double phase = 0) {
  return grid_map([=](double x, double y) {
    return g(std::hypot(x, y)) * (1 + a * std::cos(4 * (std::atan2(y, x) - phase)));
  });
}

const double bin = 0.1, r_max = 5.095;

TEST(Anisotropy, FourFoldAmplitudeIsTheModulationAtAnyRadius) {
  for (const double a : {0.4, -0.3}) {
    const ScalarMap m = modulated(ring, a);
    for (const double R : {1.5, 2.5, 4.0}) {
      const FourFold f = four_fold(m, R, bin);
      EXPECT_NEAR(f.amplitude, std::abs(a), 2e-3) << "a = " << a << ", R = " << R;
      EXPECT_NEAR(f.signed_a4, a, 2e-3) << "maxima on the axes (a > 0) or the diagonals (a < 0)";
      EXPECT_NEAR(f.b4, 0.0, 1e-6);
      EXPECT_NEAR(f.a2, 0.0, 1e-6);
      // The mean over the annulus carries g''(R) w^2 / 6 beside g(R).
      EXPECT_NEAR(f.mean, ring(R), 1e-2 * ring(R));
    }
  }
  // Turned by 10 degrees: the same amplitude, now partly in sin 4 theta.
  const FourFold t = four_fold(modulated(ring, 0.4, 10 * pi / 180), 2.5, bin);
  EXPECT_NEAR(t.amplitude, 0.4, 2e-3);
  EXPECT_NEAR(t.signed_a4, 0.4 * std::cos(40 * pi / 180), 2e-3);
  EXPECT_NEAR(t.b4, 0.4 * std::sin(40 * pi / 180), 2e-3);
}

TEST(Anisotropy, FourFoldMapIsClassedFourFoldOnTheCircleOfItsMaximum) {
  const MapShape s = classify_map(modulated(ring, 0.4), bin, r_max);
  EXPECT_EQ(s.shape.shape, ShapeClass::four_fold);
  EXPECT_EQ(to_string(s.shape.shape), "four-fold");
  EXPECT_NEAR(s.circle.radius, 2.5, 0.1);
  ASSERT_TRUE(s.anisotropy.has_value());
  EXPECT_NEAR(s.anisotropy->amplitude, 0.4, 2e-3);
  // Maxima on the diagonals are four-fold too.
  const MapShape d = classify_map(modulated(ring, -0.4), bin, r_max);
  EXPECT_EQ(d.shape.shape, ShapeClass::four_fold);
  EXPECT_NEAR(d.anisotropy->signed_a4, -0.4, 2e-3);
}

TEST(Anisotropy, IsotropicPeakIsOnePeakWithNoFourFoldPart) {
  const MapShape s = classify_map(modulated(peak, 0.0), bin, r_max);
  EXPECT_EQ(s.shape.shape, ShapeClass::one_peak);
  ASSERT_TRUE(s.anisotropy.has_value());
  // One peak: the circle where the profile falls to half, r = 2 sqrt(ln 2).
  EXPECT_NEAR(s.circle.radius, 2 * std::sqrt(std::log(2.0)), 0.02);
  EXPECT_LT(std::abs(s.anisotropy->amplitude), 1e-3);
  // A modulated one-peak map keeps its class (its maximum is on the axis) and shows its amplitude.
  const MapShape m = classify_map(modulated(peak, 0.3), bin, r_max);
  EXPECT_EQ(m.shape.shape, ShapeClass::one_peak);
  EXPECT_NEAR(m.anisotropy->amplitude, 0.3, 2e-3);
}

TEST(Anisotropy, RingStaysRing) {
  const MapShape s = classify_map(modulated(ring, 0.0), bin, r_max);
  EXPECT_EQ(s.shape.shape, ShapeClass::two_peak);
  EXPECT_LT(std::abs(s.anisotropy->amplitude), 1e-3);
  // Below the threshold (default 0.1) a weakly modulated ring stays a ring.
  const MapShape w = classify_map(modulated(ring, 0.05), bin, r_max);
  EXPECT_EQ(w.shape.shape, ShapeClass::two_peak);
  EXPECT_NEAR(w.anisotropy->amplitude, 0.05, 2e-3);
  EXPECT_EQ(classify_map(modulated(ring, 0.05), bin, r_max, 0.02, 0.04).shape.shape, ShapeClass::four_fold);
}

TEST(Anisotropy, ProfilesAlongTheAxesAndTheDiagonals) {
  const double a = 0.4;
  const DirectionalProfiles p = directional_profiles(modulated(ring, a), bin, r_max, 0.5 * bin);
  ASSERT_GT(p.x_axis.size(), 30u);
  ASSERT_GT(p.diagonal.size(), 30u);
  auto check = [&](const Profile& q, double factor, const char* name) {
    int checked = 0;
    for (std::size_t k = 0; k < q.size(); ++k) {
      if (q.r[k] < 1.0) continue;  // the strip's width matters near the axis
      // The bin mean of g about r_mean (strip points lie up to 0.05 d off the line).
      EXPECT_NEAR(q.value[k], factor * ring(q.r[k]), 0.02 * factor * ring(q.r[k])) << name << " r = " << q.r[k];
      ++checked;
    }
    EXPECT_GT(checked, 20) << name;
  };
  check(p.x_axis, 1 + a, "x axis");
  check(p.y_axis, 1 + a, "y axis");
  check(p.diagonal, 1 - a, "diagonal");
  check(p.antidiagonal, 1 - a, "antidiagonal");
}

}  // namespace
}  // namespace cvd::compare
