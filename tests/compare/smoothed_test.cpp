// Coarse-grained Boussinesq: the Hankel/erfc route against brute-force 3-D
// quadrature of the kernel times the point-force field (docs/model.md §6-§7).
#include <gtest/gtest.h>

#include <cmath>

#include "compare/boussinesq.hpp"
#include "compare/quadrature.hpp"
#include "compare/smoothed.hpp"

namespace cvd::compare {
namespace {
constexpr double pi = 3.14159265358979323846;

TEST(Smoothed, ErfcxMatchesTheDirectFormulaWhereBothWork) {
  for (double x = 5.0; x < 25.5; x += 0.75) {
    const double direct = std::exp(x * x) * std::erfc(x);
    EXPECT_NEAR(erfcx(x), direct, 1e-13 * direct) << x;
  }
  const double x = 1e4;  // asymptotic series, A&S 7.1.23
  EXPECT_NEAR(erfcx(x), (1 - 0.5 / (x * x) + 0.75 / (x * x * x * x)) / (std::sqrt(pi) * x), 1e-15 / x);
}

TEST(Smoothed, DepthTransformMatchesQuadrature) {
  const double w = 0.8;
  for (double zeta : {-1.0, 0.0, 0.4, 3.0, 12.0}) {
    for (double xi : {0.0, 0.3, 2.0, 15.0}) {
      for (auto [alpha, beta] : {std::pair{1.0, 1.0}, std::pair{1.6, -1.0}}) {
        auto f = [&](double t) {
          return std::exp(-(zeta - t) * (zeta - t) / (w * w)) / (std::sqrt(pi) * w) * (alpha + beta * xi * t) *
                 std::exp(-xi * t);
        };
        double q = 0;
        for (double a = 0; a < std::max(zeta, 0.0) + 12 * w; a += 0.25 * w)
          q += integrate_adaptive(f, a, a + 0.25 * w, 1e-16);
        EXPECT_NEAR(depth_smoothed_transform(alpha, beta, xi, zeta, w), q, 1e-12)
            << zeta << " " << xi << " " << alpha;
      }
    }
  }
}

// Brute force: spherical coordinates about the load point (rho, theta from
// the downward axis, psi), where rho^2 sigma is bounded, so a tensor Gauss
// rule converges; the kernel is cut at 7 w (e^{-49}).
struct Brute {
  double szz, trace, srz;
};
Brute brute_force(const HalfSpace& h, double w, double r0, double zeta0) {
  const double X = r0, Z = zeta0;  // target (X, 0, Z), zeta down
  const double dist = std::hypot(X, Z);
  const double rho_lo = std::max(0.0, dist - 7 * w), rho_hi = dist + 7 * w;
  const GaussRule& g = gauss_legendre(16);
  const int rho_panels = static_cast<int>(std::ceil((rho_hi - rho_lo) / (0.25 * w)));
  const int theta_panels = 16, psi_points = 96;  // psi over [0, pi], doubled: the field is even in y
  Brute out{0, 0, 0};
  for (int ip = 0; ip < rho_panels; ++ip) {
    const double a = rho_lo + ip * (rho_hi - rho_lo) / rho_panels, b = a + (rho_hi - rho_lo) / rho_panels;
    for (std::size_t i = 0; i < g.nodes.size(); ++i) {
      const double rho = 0.5 * (a + b) + 0.5 * (b - a) * g.nodes[i], wr = 0.5 * (b - a) * g.weights[i];
      for (int it = 0; it < theta_panels; ++it) {
        const double ta = it * 0.5 * pi / theta_panels, tb = ta + 0.5 * pi / theta_panels;
        for (std::size_t j = 0; j < g.nodes.size(); ++j) {
          const double th = 0.5 * (ta + tb) + 0.5 * (tb - ta) * g.nodes[j], wt = 0.5 * (tb - ta) * g.weights[j];
          const double st = std::sin(th), ct = std::cos(th);
          for (int k = 0; k < psi_points; ++k) {
            const double psi = pi * (k + 0.5) / psi_points, wp = 2 * pi / psi_points;
            const double x = rho * st * std::cos(psi), y = rho * st * std::sin(psi), z = rho * ct;
            const double d2 = (x - X) * (x - X) + y * y + (z - Z) * (z - Z);
            const double kernel = std::exp(-d2 / (w * w)) / (std::pow(pi, 1.5) * w * w * w);
            const double weight = wr * wt * wp * kernel * rho * rho * st;
            if (weight == 0) continue;
            // rho^2 sigma is bounded; evaluate sigma at a point slightly off
            // the singular origin only through the product.
            const Stress s = boussinesq_stress(h, x, y, z);
            out.szz += weight * s.zz;
            out.trace += weight * (s.xx + s.yy);
            out.srz += weight * s.xz;  // the target lies on the x axis: sigma_rz there is sigma_xz
          }
        }
      }
    }
  }
  return out;
}

TEST(Smoothed, MatchesBruteForceThreeDimensionalQuadrature) {
  const HalfSpace h{1.0, 0.3, 1.0};
  const double w = 1.0;
  const SmoothedBoussinesq sb{h.force, h.nu, w};
  struct P {
    double r, zeta;
  };
  for (const P p : {P{0.0, 2.0}, P{0.6, 0.5}, P{1.5, 3.0}, P{1.0, 0.0}, P{0.5, -0.5}}) {
    const Brute b = brute_force(h, w, p.r, p.zeta);
    const double szz = smoothed_szz(sb, p.r, p.zeta);
    EXPECT_NEAR(szz, b.szz, 2e-6 * std::abs(b.szz) + 1e-9) << p.r << " " << p.zeta;
    EXPECT_NEAR(smoothed_inplane_trace(sb, p.r, p.zeta), b.trace, 2e-6 * std::abs(b.trace) + 1e-9)
        << p.r << " " << p.zeta;
    if (p.r > 0) {
      EXPECT_NEAR(smoothed_srz(sb, p.r, p.zeta), b.srz, 2e-6 * std::abs(b.srz) + 1e-9) << p.r << " " << p.zeta;
    }
  }
}

TEST(Smoothed, NarrowKernelApproachesThePointField) {
  const double zeta = 6.0, r = 2.0;
  const double exact = boussinesq_szz(1.0, r, zeta);
  double previous = 0;
  for (double w : {0.4, 0.2, 0.1}) {
    const double err = std::abs(smoothed_szz({1.0, 0.25, w}, r, zeta) - exact);
    if (previous > 0) {
      EXPECT_NEAR(previous / err, 4.0, 0.3) << w;  // second order in w
    }
    previous = err;
  }
}

TEST(Smoothed, SlabTransformMatchesQuadratureOverTheSlab) {
  const double w = 0.8, H = 5.0;
  for (double zeta : {0.0, 3.0, 4.6, 5.0, 5.7}) {
    for (double xi : {0.0, 0.3, 2.0, 15.0}) {
      for (auto [alpha, beta] : {std::pair{1.0, 1.0}, std::pair{1.6, -1.0}}) {
        auto f = [&](double t) {
          return std::exp(-(zeta - t) * (zeta - t) / (w * w)) / (std::sqrt(pi) * w) * (alpha + beta * xi * t) *
                 std::exp(-xi * t);
        };
        double q = 0;
        for (double a = 0; a < H - 1e-12; a += 0.25 * w) q += integrate_adaptive(f, a, std::min(a + 0.25 * w, H), 1e-16);
        EXPECT_NEAR(slab_smoothed_transform(alpha, beta, xi, zeta, w, H), q, 1e-12)
            << zeta << " " << xi << " " << alpha;
      }
    }
  }
}

TEST(Smoothed, OnTheBaseOfTheSlabANarrowKernelSeesHalfTheField) {
  // At the depth where the material ends, half the kernel lies in the void:
  // the coarse-grained value tends to half the point field as w -> 0, as the
  // DEM's does on its base plane.
  const double H = 6.0, r = 2.0;
  const double exact = boussinesq_szz(1.0, r, H);
  SmoothedBoussinesq sb{1.0, 0.25, 0.05, H};
  EXPECT_NEAR(smoothed_szz(sb, r, H) / exact, 0.5, 0.01);
  // Far above the base the slab and the half-space agree.
  sb.omega = 0.5;
  SmoothedBoussinesq half{1.0, 0.25, 0.5};
  EXPECT_NEAR(smoothed_szz(sb, r, 2.0), smoothed_szz(half, r, 2.0), 1e-9 * smoothed_szz(half, r, 2.0));
}

}  // namespace
}  // namespace cvd::compare
