// J0 and J1 as the Hankel integrals use them, against mpmath at 40 digits
// (tests/compare/data/bessel_j01_mpmath.csv; the command that wrote it is in
// make_bessel_table.py beside it).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "compare/bessel.hpp"

namespace cvd::compare {
namespace {

struct OracleRow {
  double x;
  long double j0, j1;
};

std::vector<OracleRow> oracle() {
  const std::string path = std::string(CVD_SOURCE_DIR) + "/tests/compare/data/bessel_j01_mpmath.csv";
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::vector<OracleRow> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    OracleRow r{};
    char comma = 0;
    s >> r.x >> comma >> r.j0 >> comma >> r.j1;
    EXPECT_TRUE(s) << path << ": " << line;
    rows.push_back(r);
  }
  return rows;
}

// Within 4e-16 of the true value everywhere (x in [0, 5000]): a few ulps
// of 1, the absolute error a sum of J0 x f(x) panels sees. The former
// hand-written series and asymptotic expansion reached 4.6e-15 there,
// std::cyl_bessel_j 3.6e-13 (it loses the phase x - pi/4 for large x).
TEST(Bessel, AgreesWithAHighPrecisionOracle) {
  const auto rows = oracle();
  ASSERT_GT(rows.size(), 1000u);
  double worst0 = 0, worst1 = 0, at0 = 0, at1 = 0;
  for (const auto& r : rows) {
    const double e0 = static_cast<double>(std::fabs(bessel_j0(r.x) - r.j0));
    const double e1 = static_cast<double>(std::fabs(bessel_j1(r.x) - r.j1));
    if (e0 > worst0) worst0 = e0, at0 = r.x;
    if (e1 > worst1) worst1 = e1, at1 = r.x;
  }
  EXPECT_LT(worst0, 4e-16) << "at x = " << at0;
  EXPECT_LT(worst1, 4e-16) << "at x = " << at1;
}

TEST(Bessel, ParityAndTheOrigin) {
  EXPECT_EQ(bessel_j0(0), 1.0);
  EXPECT_EQ(bessel_j1(0), 0.0);
  EXPECT_EQ(bessel_j0(-7.3), bessel_j0(7.3));   // J0 is even
  EXPECT_EQ(bessel_j1(-1.3), -bessel_j1(1.3));  // J1 is odd
}

}  // namespace
}  // namespace cvd::compare
