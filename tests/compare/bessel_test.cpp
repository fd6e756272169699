#include <gtest/gtest.h>

#include <cmath>

#include "compare/bessel.hpp"

namespace cvd::compare {
namespace {

TEST(Bessel, AgreesWithTheStandardLibrary) {
  double worst0 = 0, worst1 = 0;
  for (double x = 0; x < 400; x += 0.0137) {
    // Beyond x ~ 25 both codes lose the phase x - pi/4 to rounding of x
    // itself (ulp ~ 1e-16 x), so the error is measured against that scale.
    worst0 = std::max(worst0, std::abs(bessel_j0(x) - std::cyl_bessel_j(0.0, x)) / (1 + x));
    worst1 = std::max(worst1, std::abs(bessel_j1(x) - std::cyl_bessel_j(1.0, x)) / (1 + x));
  }
  EXPECT_LT(worst0, 1e-15);
  EXPECT_LT(worst1, 1e-15);
  EXPECT_NEAR(bessel_j1(-1.3), -std::cyl_bessel_j(1.0, 1.3), 1e-15);
  EXPECT_EQ(bessel_j0(0), 1.0);
}

}  // namespace
}  // namespace cvd::compare
