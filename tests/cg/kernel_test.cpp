// The closed-form line integral against adaptive quadrature of the truncated
// kernel (docs/model.md §6), over near, far, short-branch, long-branch and
// cutoff cases. The quadrature finds the cutoff crossings itself (sampling
// and bisection on |p + s b| - c), so it shares nothing with the closed form
// but the kernel's definition.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>
#include <vector>

#include "dem/cg/coarse_grain.hpp"
#include "dem/cg/gaussian_kernel.hpp"
#include "dem/cg/kernel.hpp"
#include "tests/cg/quadrature.hpp"

namespace cvd::cg {
namespace {

constexpr double pi = 3.14159265358979323846;

// The kernel written out from its definition.
double phi_truncated(double r2, double w, double c) {
  if (r2 >= c * c) return 0.0;
  const double a = c / w;
  const double mass = std::erf(a) - 2.0 / std::sqrt(pi) * a * std::exp(-a * a);
  return std::exp(-r2 / (w * w)) / (std::pow(pi, 1.5) * w * w * w * mass);
}

double by_quadrature(const Vec3& p, const Vec3& b, double w, double c) {
  auto r2 = [&](double s) {
    const double x = p[0] + s * b[0], y = p[1] + s * b[1], z = p[2] + s * b[2];
    return x * x + y * y + z * z;
  };
  auto inside = [&](double s) { return r2(s) < c * c; };
  // Break points where the segment crosses the sphere.
  std::vector<double> cuts{0.0};
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    double lo = double(i) / n, hi = double(i + 1) / n;
    if (inside(lo) == inside(hi)) continue;
    const bool in_lo = inside(lo);
    for (int it = 0; it < 200 && hi - lo > 1e-17; ++it) {
      const double m = 0.5 * (lo + hi);
      (inside(m) == in_lo ? lo : hi) = m;
    }
    cuts.push_back(0.5 * (lo + hi));
  }
  cuts.push_back(1.0);
  auto f = [&](double s) { return phi_truncated(r2(s), w, c); };
  const double peak = phi_truncated(0, w, c);
  double sum = 0;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i)
    sum += test::integrate(f, cuts[i], cuts[i + 1], 1e-16 * peak);
  return sum;
}

struct Case {
  const char* what;
  Vec3 p, b;
  double w = 1, cutoff = 3;
};

void expect_match(const Case& c) {
  const Kernel k = make_kernel(c.w, c.cutoff);
  const double closed = line_weight(k, c.p, c.b);
  const double quad = by_quadrature(c.p, c.b, c.w, c.cutoff * c.w);
  const double scale = std::max(std::abs(quad), 1e-300);
  EXPECT_LE(std::abs(closed - quad), 1e-10 * scale)
      << c.what << ": closed " << closed << " quadrature " << quad;
}

TEST(LineIntegral, NearAndOnTheSegment) {
  expect_match({"point at the centre", {0, 0, 0}, {0.3, -0.5, 0.8}});
  expect_match({"point mid-branch", {-0.1, 0.2, -0.4}, {-0.2, 0.4, -0.8}});
  expect_match({"point beside the branch", {0.3, 0.1, 0.2}, {1, 0, 0}});
  expect_match({"narrow kernel", {0.05, 0.0, 0.01}, {0.0, 0.0, 1.0}, 0.2, 3});
}

TEST(LineIntegral, FarField) {
  expect_match({"2.5 w away, along", {2.5, 0, 0}, {-0.8, 0, 0.6}});
  expect_match({"2.9 w away, across", {0, 2.9, 0}, {1, 0, 0}});
  expect_match({"far with wide cutoff", {5.5, 0.4, 0.2}, {0.7, 0.7, 0}, 1.0, 8});
  expect_match({"very far, wide cutoff", {0, 0, 9.0}, {0.5, 0.0, -0.8}, 1.0, 12});
  // Both u's large and of one sign: erf differences near 1 would cancel.
  expect_match({"behind the end, wide cutoff", {7.0, 0, 0}, {-1.0, 0, 0}, 1.0, 10});
  expect_match({"before the start, wide cutoff", {-7.0, 0, 0}, {-1.0, 0, 0}, 1.0, 10});
}

TEST(LineIntegral, ShortBranch) {
  for (double len : {1e-12, 1e-8, 1e-5, 5e-4, 9.5e-4, 1e-3, 3e-3, 2e-2}) {
    expect_match({"short, near", {0.4, -0.3, 0.2}, {len, 0.5 * len, -0.2 * len}});
    expect_match({"short, far", {2.0, 1.5, 0.5}, {0.6 * len, 0.8 * len, 0}});
  }
  // The point limit: psi -> phi_c(p).
  const Kernel k = make_kernel(1, 3);
  const Vec3 p{0.7, -0.2, 0.1};
  EXPECT_NEAR(line_weight(k, p, {0, 0, 0}), point_weight(k, p), 1e-15);
  EXPECT_NEAR(point_weight(k, p), phi_truncated(0.54, 1, 3), 1e-15);
}

TEST(LineIntegral, LongBranch) {
  expect_match({"two diameters", {0.5, 0.2, 0.1}, {2.0, 0.0, 0.0}});
  expect_match({"five w, oblique", {1.0, -2.0, 0.5}, {3.0, -4.0, 0.0}});
  expect_match({"twenty w, narrow kernel", {0.3, 0.1, -0.2}, {2.0, 1.0, 2.0}, 0.15, 3});
}

TEST(LineIntegral, CutoffCases) {
  expect_match({"starts inside, leaves", {2.5, 0, 0}, {-1.0, 0, 0}});   // ends at 3.5
  expect_match({"enters from outside", {-3.4, 0.5, 0}, {-1.0, 0, 0}});  // starts outside, ends inside
  expect_match({"crosses the sphere twice", {-4.0, 1.0, 0}, {-8.0, 0, 0}});
  expect_match({"crosses near tangency", {-4.0, 2.999, 0}, {-8.0, 0, 0}});
  expect_match({"ends exactly at the cutoff", {3.0, 0, 0}, {1.0, 0, 0}});
  EXPECT_EQ(line_weight(make_kernel(1, 3), {-4.0, 3.01, 0}, {-8.0, 0, 0}), 0.0) << "passes outside";
  EXPECT_EQ(line_weight(make_kernel(1, 3), {4.0, 0, 0}, {-1.0, 0, 0}), 0.0) << "entirely outside";
  expect_match({"cutoff 1 omega", {0.5, 0.5, 0}, {-1.5, 0, 0.3}, 1.0, 1.0});
  expect_match({"cutoff 1.5 omega, crossing", {1.2, 0.4, 0}, {2.0, 0.1, 0}, 1.0, 1.5});
}

TEST(LineIntegral, RandomCasesAgainstQuadrature) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int t = 0; t < 300; ++t) {
    const double w = 0.3 + 1.5 * (u(rng) + 1), len = std::pow(10.0, 2.0 * u(rng));
    Vec3 b{u(rng), u(rng), u(rng)};
    const double nb = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
    for (auto& x : b) x *= len / nb;
    const Vec3 p{3.5 * w * u(rng), 3.5 * w * u(rng), 3.5 * w * u(rng)};
    expect_match({"random", p, b, w, 3.0});
  }
}

// The row form (exp advanced by recurrence) against the point form, on long
// rows that cross the cutoff sphere and pass the reseeding points. `row` is
// the row form under test: this file's (portable) instantiation, or the
// engine's as compiled in cvd_cg (portable, or its AVX-512 build).
template <class RowFn>
double worst_row_vs_point(RowFn row_form, double cutoff, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0;
  for (int t = 0; t < 200; ++t) {
    const double w = 0.5 + u(rng) * 0.3, len = std::pow(10.0, 1.5 * u(rng) - 0.5);
    const Kernel k = make_kernel(w, cutoff);
    Vec3 b{u(rng), u(rng), u(rng)};
    const double nb = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
    for (auto& x : b) x *= len / nb;
    const Branch br(b);
    const double h = 0.005 + 0.05 * (u(rng) + 1);
    Vec3 step{u(rng), u(rng), u(rng)};
    const double ns = std::sqrt(step[0] * step[0] + step[1] * step[1] + step[2] * step[2]);
    for (auto& x : step) x *= h / ns;
    // A row through a point near the branch, spanning the sphere of radius
    // cutoff + |b|/2 about its midpoint (as the scatter's rows do).
    const double reach = k.radius + 0.5 * len;
    const int count = static_cast<int>(2 * reach / h) + 1;
    const Vec3 q{-0.5 * b[0] + k.radius * 0.5 * u(rng), -0.5 * b[1] + k.radius * 0.5 * u(rng),
                 -0.5 * b[2] + k.radius * 0.5 * u(rng)};
    const Vec3 p0{q[0] - reach * step[0] / h, q[1] - reach * step[1] / h, q[2] - reach * step[2] / h};
    std::vector<double> row(count), ref(count);
    row_form(k, p0, step, count, br, row.data());
    double peak = 0;
    for (int i = 0; i < count; ++i) {
      const Vec3 p{p0[0] + i * step[0], p0[1] + i * step[1], p0[2] + i * step[2]};
      ref[static_cast<std::size_t>(i)] = line_weight(k, p, br);
      peak = std::max(peak, ref[static_cast<std::size_t>(i)]);
    }
    // Relative to the row's largest weight: near tangency to the cutoff
    // sphere the interval ends are ill-conditioned in either form, where the
    // weight is tiny.
    for (int i = 0; i < count; ++i)
      if (peak > 0) worst = std::max(worst, std::abs(row[static_cast<std::size_t>(i)] - ref[static_cast<std::size_t>(i)]) / peak);
  }
  return worst;
}

TEST(LineIntegral, RowFormMatchesPointForm) {
  const double worst = worst_row_vs_point(
      [](const Kernel& k, const Vec3& p0, const Vec3& step, int count, const Branch& br, double* w) {
        line_weights_row(k, p0, step, count, br, w);
      },
      3.0, 99);
  std::cout << "[ measured ] row form vs point form, worst difference / row peak: " << worst << "\n";
  EXPECT_LT(worst, 1e-12);
}

// The engine's row forms, each build its own test (a build this CPU cannot
// run is reported skipped), at cutoffs that keep every argument in ErfcWide
// (1.5, 3) and one that sends points to the scalar route (5).
class CgRouteRowForm : public testing::TestWithParam<CgRoute> {};

TEST_P(CgRouteRowForm, MatchesPointForm) {
  const CgRoute route = GetParam();
  if (!cg_route_available(route))
    GTEST_SKIP() << "route " << cg_route_name(route) << " not built or not supported by this CPU: not run";
  std::cout << "[ route    ] " << cg_route_name(route) << ": run\n";
  for (double cutoff : {1.5, 3.0, 5.0}) {
    const double worst = worst_row_vs_point(
        [route](const Kernel& k, const Vec3& p0, const Vec3& step, int count, const Branch& br, double* w) {
          engine_line_weights_row(k, p0, step, count, br, w, route);
        },
        cutoff, 7);
    std::cout << "[ measured ] " << cg_route_name(route) << " row form, cutoff " << cutoff
              << ": worst difference from the point form / row peak: " << worst << "\n";
    EXPECT_LT(worst, 1e-12) << "cutoff " << cutoff;
  }
}

INSTANTIATE_TEST_SUITE_P(LineIntegral, CgRouteRowForm,
                         testing::Values(CgRoute::portable, CgRoute::avx2, CgRoute::avx512),
                         [](const testing::TestParamInfo<CgRoute>& route_info) { return std::string(cg_route_name(route_info.param)); });

TEST(Kernel, WideErfcTableMatchesTheLibrary) {
  const ErfcWide& t = erfc_wide();
  double worst = 0;
  for (int i = 0; i < 350000; ++i) {
    const double u = ErfcWide::u_max * i / 350000.0;
    worst = std::max(worst, std::abs(t(u) - std::erfc(u)) / std::erfc(u));
  }
  std::cout << "[ measured ] 16-cell erfc table, worst relative error on [0, 3.5): " << worst << "\n";
  EXPECT_LT(worst, 1e-14);
}

TEST(Kernel, ErfcTableMatchesTheLibrary) {
  const ErfcTable& t = erfc_table();
  double worst = 0;
  for (int i = 0; i <= 200000; ++i) {
    const double u = 5.0 * i / 200000.0;
    worst = std::max(worst, std::abs(t(u) - std::erfc(u)) / std::erfc(u));
  }
  std::cout << "[ measured ] erfc table, worst relative error on [0, 5]: " << worst << "\n";
  EXPECT_LT(worst, 1e-14);
}

TEST(Kernel, TruncatedKernelHasUnitMass) {
  // Radial quadrature of 4 pi r^2 phi_c(r) over [0, c].
  for (double cutoff : {1.0, 2.0, 3.0, 5.0}) {
    const Kernel k = make_kernel(0.7, cutoff);
    const double m = test::integrate(
        [&](double r) { return 4 * pi * r * r * point_weight(k, {r, 0, 0}); }, 0, k.radius, 1e-15);
    EXPECT_NEAR(m, 1.0, 1e-12) << "cutoff " << cutoff;
  }
}

// The one definition of the kernel's normalisations (dem/cg/gaussian_kernel.hpp):
// each truncated kernel integrates to one over its sphere, disc or line, by
// adaptive quadrature in the radius (4 pi r^2, 2 pi r, 2 dr), for several
// widths and cutoffs, and the coarse-graining's Kernel carries them.
TEST(GaussianKernel, EachNormalisationIntegratesToOne) {
  for (double w : {0.5, 1.0, 2.5})
    for (double c : {1.0, 2.0, 3.0}) {
      const double R = c * w;
      auto g = [&](double r) { return std::exp(-r * r / (w * w)); };
      const double v3 = test::integrate([&](double r) { return 4 * pi * r * r * g(r); }, 0, R, 1e-14);
      const double v2 = test::integrate([&](double r) { return 2 * pi * r * g(r); }, 0, R, 1e-14);
      const double v1 = test::integrate([&](double r) { return 2 * g(r); }, 0, 40 * w, 1e-14);
      EXPECT_NEAR(gaussian::norm_3d(w, c) * v3, 1.0, 1e-12) << w << " " << c;
      EXPECT_NEAR(gaussian::norm_2d(w, c) * v2, 1.0, 1e-12) << w << " " << c;
      EXPECT_NEAR(gaussian::norm_1d(w) * v1, 1.0, 1e-12) << w;
      // The line term's factor is the point factor times sqrt(pi) w / 2 (one Gaussian direction integrated).
      EXPECT_NEAR(gaussian::line_norm(w, c), gaussian::norm_3d(w, c) * std::sqrt(pi) * w / 2, 1e-15 * gaussian::line_norm(w, c));
      const Kernel k = make_kernel(w, c);
      EXPECT_EQ(k.point_norm, gaussian::norm_3d(w, c));
      EXPECT_EQ(k.line_norm, gaussian::line_norm(w, c));
    }
}

}  // namespace
}  // namespace cvd::cg
