// Finite layer on a rigid base: the closed-form base transfer functions
// against the wavenumber-by-wavenumber boundary-value solve, the half-space
// limit, force balance and the boundary conditions in real space.
#include <gtest/gtest.h>

#include <cmath>

#include "compare/boussinesq.hpp"
#include "compare/layer.hpp"
#include "compare/quadrature.hpp"

namespace cvd::compare {
namespace {
constexpr double pi = 3.14159265358979323846;

TEST(Layer, SmoothBaseSolveReproducesPhysicsMdTransfer) {
  Layer L{2.0, 0.3, BaseCondition::smooth};
  for (double s : {0.01, 0.3, 1.0, 2.5, 7.0, 19.0, 25.0}) {
    const double xi = s / L.thickness;
    const double solved = -2 * pi * layer_transforms(L, xi, L.thickness).szz;
    const double closed = 2 * (std::sinh(s) + s * std::cosh(s)) / (std::sinh(2 * s) + 2 * s);
    EXPECT_NEAR(solved, closed, 1e-9 * std::max(1.0, closed)) << "s " << s;
    EXPECT_NEAR(base_transfer_smooth(s), closed, 1e-13 * closed) << "s " << s;
  }
}

TEST(Layer, BondedBaseClosedFormMatchesTheSolve) {
  for (double nu : {0.0, 0.25, 0.45}) {
    Layer L{1.5, nu, BaseCondition::bonded};
    for (double s : {0.01, 0.5, 1.0, 3.0, 10.0, 19.9, 20.1, 30.0}) {
      const double solved = -2 * pi * layer_transforms(L, s / L.thickness, L.thickness).szz;
      EXPECT_NEAR(base_transfer_bonded(s, nu), solved, 1e-9 * std::max(1e-3, solved)) << nu << " " << s;
    }
    EXPECT_NEAR(base_transfer_bonded(0.0, nu), 1.0, 1e-15);  // force balance at xi = 0
  }
}

TEST(Layer, HalfSpaceTransformsInvertToBoussinesq) {
  const double nu = 0.3;
  const HalfSpace h{1.0, nu, 1.0};
  for (double zeta : {0.5, 2.0}) {
    for (double r : {0.0, 0.7, 3.0}) {
      HankelOptions o;
      o.xi_scale = 1.0 / zeta;
      auto inv = [&](auto member, int order) {
        return hankel_integral([&](double xi) { return xi * (halfspace_transforms(nu, xi, zeta).*member); },
                               order, r, o);
      };
      const Stress s = boussinesq_stress(h, r, 0, zeta);
      const Displacement u = boussinesq_displacement(h, r, 0, zeta);
      EXPECT_NEAR(-inv(&LayerTransforms::szz, 0), s.zz, 1e-10);
      EXPECT_NEAR(-inv(&LayerTransforms::trace, 0), s.xx + s.yy, 1e-10);
      EXPECT_NEAR(inv(&LayerTransforms::uz_2g, 0) / 2, -u.z, 1e-10);
      if (r > 0) {
        EXPECT_NEAR(inv(&LayerTransforms::srz, 1), s.xz, 1e-10);
        EXPECT_NEAR(inv(&LayerTransforms::ur_2g, 1) / 2, u.x, 1e-10);
      }
    }
  }
}

TEST(Layer, ThickLayerTendsToTheHalfSpace) {
  const double zeta = 1.0, r = 0.8;
  const HalfSpace h{1.0, 0.25, 1.0};
  const double ref = boussinesq_stress(h, r, 0, zeta).zz;
  for (auto base : {BaseCondition::smooth, BaseCondition::bonded}) {
    double previous = 0;
    for (double H : {20.0, 40.0, 80.0}) {
      const double err = std::abs(layer_field(Layer{H, 0.25, base}, r, zeta).szz - ref) / ref;
      EXPECT_LT(err, 100.0 / (H * H * H * H));
      // The base's correction is a smooth field of order F/H^2 whose sigma_zz
      // vanishes at the free surface with its slope (no traction there), so
      // near the top it is of order F zeta^2/H^4: fourth order in 1/H.
      if (previous > 0) {
        EXPECT_NEAR(previous / err, 16.0, 1.5) << "H " << H;
      }
      previous = err;
    }
  }
}

TEST(Layer, BaseStressIntegratesToTheForce) {
  for (auto base : {BaseCondition::smooth, BaseCondition::bonded}) {
    const Layer L{3.0, 0.3, base, 2.5};
    double total = 0;
    for (double a = 0; a < 20 * L.thickness; a += 0.5 * L.thickness)
      total += integrate_adaptive([&](double r) { return 2 * pi * r * layer_base_szz(L, r); }, a,
                                  a + 0.5 * L.thickness, 1e-10);
    EXPECT_NEAR(total / L.force, 1.0, 1e-7);
  }
}

// The force inside radius R on a plane at depth zeta, two independent ways:
// the radial quadrature of layer_szz (real space), and the Hankel form
//   F_in(R) = F [1 - zeta^3/(R^2 + zeta^2)^{3/2}] - 2 pi R F int_0^inf dS(xi, zeta) J1(xi R) dxi
// (the half-space part in closed form; the base's reflection dS integrated
// over the disc, int_0^R 2 pi r J0(xi r) dr = 2 pi R J1(xi R)/xi), which
// never evaluates sigma_zz at large r. They agree, so the layer field keeps
// its accuracy out to 20 d, and the force a finite grid misses is the field's
// real tail: H = 6, bonded, nu = 0.3 (the kernel-average test's layer) keeps
// 1.84 % of F outside r = 16 on the base and 1.32 % outside 20 (0.43 % and
// 0.41 % at mid-depth); outside the squares of half-width 16 and 20 on the
// base, 1.59 % and 1.01 %: the 1.4 % and 0.9 % the kernel-average test's
// grid misses (its depth nodes span mid-depth to the base).
TEST(Layer, ForceOutsideARadiusIsTheRealTail) {
  const Layer L{6.0, 0.3, BaseCondition::bonded, 1.0, 1.0};
  for (double zeta : {3.0, 4.5, 6.0})
    for (double R : {16.0, 20.0}) {
      SCOPED_TRACE(::testing::Message() << "zeta " << zeta << " R " << R);
      double real_space = 0;
      const double piece = 0.5;
      for (double a = 0; a < R - 1e-12; a += piece)
        real_space += integrate_adaptive(
            [&](double r) { return 2 * pi * r * (zeta < L.thickness ? layer_szz(L, r, zeta) : layer_base_szz(L, r)); },
            a, a + piece, 1e-12);
      HankelOptions o;
      o.xi_scale = 1.0 / (2 * L.thickness - zeta);
      o.rel_tol = 1e-12;
      o.abs_tol = 1e-16;
      const double reflection = hankel_integral(
          [&](double xi) { return layer_transforms(L, xi, zeta).szz - halfspace_transforms(L.nu, xi, zeta).szz; }, 1,
          R, o);
      const double hankel = L.force * (1 - std::pow(zeta, 3) / std::pow(R * R + zeta * zeta, 1.5)) -
                            2 * pi * R * L.force * reflection;
      std::printf("[ measured ] zeta %.1f R %.0f: outside %.6f F (real space), %.6f F (Hankel)\n", zeta, R,
                  1 - real_space / L.force, 1 - hankel / L.force);
      EXPECT_NEAR(real_space, hankel, 1e-8 * L.force);
      EXPECT_GT(1 - hankel / L.force, 0) << "a tail, not an excess";
    }
  // On a square grid of half-width a (the kernel-average test's plane), the
  // force inside is (4/pi) int_0^{pi/4} F_in(a / cos theta) dtheta.
  auto inside = [&](double R, double zeta) {
    HankelOptions o;
    o.xi_scale = 1.0 / (2 * L.thickness - zeta);
    o.rel_tol = 1e-12;
    o.abs_tol = 1e-16;
    const double reflection = hankel_integral(
        [&](double xi) { return layer_transforms(L, xi, zeta).szz - halfspace_transforms(L.nu, xi, zeta).szz; }, 1, R,
        o);
    return L.force * (1 - std::pow(zeta, 3) / std::pow(R * R + zeta * zeta, 1.5)) - 2 * pi * R * L.force * reflection;
  };
  const GaussRule& g = gauss_legendre(16);
  for (double a : {16.0, 20.0}) {
    double square = 0;
    for (std::size_t k = 0; k < g.nodes.size(); ++k) {
      const double theta = pi / 8 * (g.nodes[k] + 1);
      square += pi / 8 * g.weights[k] * inside(a / std::cos(theta), L.thickness);
    }
    square *= 4 / pi;
    std::printf("[ measured ] base, square of half-width %.0f: outside %.6f F\n", a, 1 - square / L.force);
    EXPECT_LT(1 - square / L.force, 1 - inside(a, L.thickness) / L.force);
    EXPECT_GT(1 - square / L.force, 1 - inside(a * std::sqrt(2.0), L.thickness) / L.force);
  }
}

TEST(Layer, BoundaryConditionsHoldInRealSpace) {
  for (auto base : {BaseCondition::smooth, BaseCondition::bonded}) {
    const Layer L{2.0, 0.25, base};
    for (double r : {0.0, 0.9, 2.5}) {
      const AxisymmetricField f = layer_field(L, r, L.thickness);
      const double scale = 1.0 / (L.thickness * L.thickness);
      EXPECT_NEAR(f.u_z * L.thickness, 0.0, 1e-8) << r;
      if (base == BaseCondition::smooth) {
        EXPECT_NEAR(f.srz / scale, 0.0, 1e-8) << r;
      } else {
        EXPECT_NEAR(f.u_r * L.thickness, 0.0, 1e-8) << r;
      }
      EXPECT_NEAR(f.szz, layer_base_szz(L, r), 1e-9 * scale) << r;  // two routes to the same number
      if (r > 0) {
        EXPECT_NEAR(layer_field(L, r, 0.0).szz, 0.0, 1e-8);  // loaded surface is free off the axis
      }
    }
    // The rigid base raises the base stress on the axis above the half-space value.
    EXPECT_GT(layer_base_szz(L, 0), boussinesq_szz(1.0, 0, L.thickness));
  }
}

}  // namespace
}  // namespace cvd::compare
