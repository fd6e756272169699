// Boussinesq half-space: checked against equilibrium, Hooke's law linking the
// independent stress and displacement formulae, force balance, the free
// surface and the FWHM formula (docs/model.md §7).
#include <gtest/gtest.h>

#include <cmath>

#include "compare/boussinesq.hpp"
#include "compare/quadrature.hpp"

namespace cvd::compare {
namespace {
constexpr double pi = 3.14159265358979323846;

// Field in the toolkit frame, load point at the origin, z = -zeta.
Stress stress_at(const HalfSpace& h, double x, double y, double z) { return boussinesq_stress(h, x, y, -z); }

double component(const Stress& s, int a, int b) {
  const double m[3][3] = {{s.xx, s.xy, s.xz}, {s.xy, s.yy, s.yz}, {s.xz, s.yz, s.zz}};
  return m[a][b];
}

struct Probe {
  double x, y, z;
};
const Probe probes[] = {{0.3, 0.2, -1.0}, {1.5, -0.7, -0.4}, {-2.0, 1.0, -3.0}, {0.0, 0.0, -2.0},
                        {0.05, 0.0, -0.8}, {4.0, 3.0, -0.2}};

TEST(Boussinesq, DivergenceOfStressVanishesAwayFromTheLoad) {
  const HalfSpace h{2.0, 0.3, 1.0};
  const double step = 1e-4;
  for (const auto& p : probes) {
    const double X[3] = {p.x, p.y, p.z};
    const double rho = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
    const double scale = h.force / (rho * rho * rho);  // |d sigma / dx|
    for (int a = 0; a < 3; ++a) {
      double div = 0;
      for (int b = 0; b < 3; ++b) {
        double xp[3] = {X[0], X[1], X[2]}, xm[3] = {X[0], X[1], X[2]};
        xp[b] += step;
        xm[b] -= step;
        div += (component(stress_at(h, xp[0], xp[1], xp[2]), a, b) -
                component(stress_at(h, xm[0], xm[1], xm[2]), a, b)) / (2 * step);
      }
      EXPECT_NEAR(div / scale, 0.0, 1e-6) << "row " << a << " at " << p.x << "," << p.y << "," << p.z;
    }
  }
}

TEST(Boussinesq, StressFollowsFromDisplacementsByHookesLaw) {
  const HalfSpace h{1.5, 0.27, 3.0};
  const double lambda = 2 * h.shear_modulus * h.nu / (1 - 2 * h.nu);
  const double step = 1e-5;
  for (const auto& p : probes) {
    const double X[3] = {p.x, p.y, p.z};
    double grad[3][3];  // grad[i][j] = d u_i / d x_j
    for (int j = 0; j < 3; ++j) {
      double xp[3] = {X[0], X[1], X[2]}, xm[3] = {X[0], X[1], X[2]};
      xp[j] += step;
      xm[j] -= step;
      const Displacement up = boussinesq_displacement(h, xp[0], xp[1], -xp[2]);
      const Displacement um = boussinesq_displacement(h, xm[0], xm[1], -xm[2]);
      const double dp[3] = {up.x, up.y, up.z}, dm[3] = {um.x, um.y, um.z};
      for (int i = 0; i < 3; ++i) grad[i][j] = (dp[i] - dm[i]) / (2 * step);
    }
    const double tr = grad[0][0] + grad[1][1] + grad[2][2];
    const Stress s = stress_at(h, p.x, p.y, p.z);
    const double rho2 = p.x * p.x + p.y * p.y + p.z * p.z;
    const double scale = h.force / rho2;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        const double tension = lambda * tr * (a == b) + h.shear_modulus * (grad[a][b] + grad[b][a]);
        EXPECT_NEAR((-tension - component(s, a, b)) / scale, 0.0, 1e-7)
            << "component " << a << b << " at " << p.x << "," << p.y << "," << p.z;
      }
  }
}

TEST(Boussinesq, VerticalStressOnAnyHorizontalPlaneCarriesTheForce) {
  const double F = 3.7;
  for (double zeta : {0.1, 1.0, 9.69}) {
    // 2 pi integral r sigma_zz dr on [0, 1e4 zeta] in geometric panels; the
    // tail beyond R is F zeta^3/R^3 = 1e-12 F.
    double total = 0, a = 0, b = 0.05 * zeta;
    while (a < 1e4 * zeta) {
      total += integrate_adaptive([&](double r) { return 2 * pi * r * boussinesq_szz(F, r, zeta); }, a, b,
                                  1e-14 * F);
      a = b;
      b *= 1.5;
    }
    EXPECT_NEAR(total / F, 1.0, 1e-10) << "depth " << zeta;
  }
}

TEST(Boussinesq, LoadedSurfaceIsTractionFreeOffTheAxis) {
  const HalfSpace h{1.0, 0.25, 1.0};
  for (double x : {0.5, 1.0, 3.0}) {
    const Stress s = boussinesq_stress(h, x, 0.4 * x, 0.0);
    EXPECT_EQ(s.zz, 0.0);
    EXPECT_EQ(s.xz, 0.0);
    EXPECT_EQ(s.yz, 0.0);
    // Surface settlement (Johnson eq. 3.22): u_zeta = (1-nu) F / (2 pi G r).
    const Displacement u = boussinesq_displacement(h, x, 0.4 * x, 0.0);
    const double r = std::hypot(x, 0.4 * x);
    EXPECT_NEAR(-u.z, (1 - h.nu) * h.force / (2 * pi * h.shear_modulus * r), 1e-14);
  }
}

TEST(Boussinesq, AxisValuesAreFiniteAndMatchTheLimit) {
  const HalfSpace h{1.0, 0.2, 1.0};
  const Stress on = boussinesq_stress(h, 0, 0, 2.0), near = boussinesq_stress(h, 1e-6, 0, 2.0);
  EXPECT_NEAR(on.xx, near.xx, 1e-12);
  EXPECT_NEAR(on.yy, near.yy, 1e-12);
  EXPECT_NEAR(on.zz, 3.0 / (2 * pi * 4.0), 1e-15);
}

TEST(Boussinesq, HalfWidthFormulaMatchesTheFieldItself) {
  for (double depth : {1.0, 4.0, 9.69}) {
    const double peak = boussinesq_szz(1.0, 0, depth);
    double lo = 0, hi = 5 * depth;  // bisection on sigma_zz(r) = peak / 2
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      (boussinesq_szz(1.0, mid, depth) > 0.5 * peak ? lo : hi) = mid;
    }
    EXPECT_NEAR(boussinesq_fwhm(depth), 2 * lo, 1e-12 * depth);
  }
  EXPECT_NEAR(boussinesq_fwhm(1.0), 1.1305, 1e-4);  // 2 sqrt(2^0.4 - 1)
}

}  // namespace
}  // namespace cvd::compare
