// Metrics on synthetic maps with known answers (docs/model.md §8).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "compare/boussinesq.hpp"
#include "compare/fit.hpp"
#include "compare/profile.hpp"
#include "compare/smoothed.hpp"

namespace cvd::compare {
namespace {

// Points of a square base grid, side L, spacing h, centred on the axis
// (as dem/cg/grid.hpp lays them out: both ends included).
ScalarMap square_grid(double L, double h) {
  ScalarMap m;
  const int n = static_cast<int>(std::round(L / h));
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      m.x.push_back(-0.5 * L + L * i / n);
      m.y.push_back(-0.5 * L + L * j / n);
      m.value.push_back(0);
    }
  return m;
}

const RadialModel point_boussinesq = [](double r, double depth) { return boussinesq_szz(1.0, r, depth); };

TEST(Metrics, BoussinesqMapGivesWidthRatioOneAndItsForce) {
  const double L = 20.09, depth = 9.69, F = 3.0, bin = 0.1;  // the 14-layer, n = 14 box
  const ScalarMap map = sample_radial(square_grid(L, 0.1), [&](double r) { return boussinesq_szz(F, r, depth); });
  const Profile p = circular_profile(map, bin, 0.5 * L);
  const Profile ref = model_profile(map, bin, 0.5 * L, point_boussinesq, depth);
  EXPECT_NEAR(fwhm(p) / fwhm(ref), 1.0, 1e-6);
  const ForceFit fit = fit_force(map, bin, 0.5 * L, point_boussinesq, depth);
  EXPECT_NEAR(fit.force / F, 1.0, 1e-6);
  EXPECT_LT(fit.relative_residual, 1e-6);
  // The interpolated width itself against 2 H sqrt(2^(2/5) - 1): the bin
  // averages (debiased) and the cubic interpolation cost less than 1e-6.
  EXPECT_NEAR(fwhm(p) / boussinesq_fwhm(depth), 1.0, 1e-6);
  EXPECT_EQ(classify_shape(p).shape, ShapeClass::one_peak);
  EXPECT_NEAR(axis_value(p) / boussinesq_szz(F, 0, depth), 1.0, 1e-4);
}

TEST(Metrics, CoarseGrainedBoussinesqMapFitsItsOwnForce) {
  // depth 4: at the 7-lattice box's depth 9.69 the profile does not fall to
  // half within the box and the width is undefined (see the next assertion).
  const double L = 10.19, depth = 4.0, F = 0.5, bin = 0.2;
  const SmoothedBoussinesq sb{1.0, 0.25, 1.0};
  ScalarMap map = square_grid(L, 0.2);
  // Direct Hankel evaluation at every point (no table), reusing equal radii.
  std::map<long, double> cache;
  for (std::size_t i = 0; i < map.size(); ++i) {
    const double r = std::hypot(map.x[i], map.y[i]);
    const long key = std::lround(r * 1e9);
    auto it = cache.find(key);
    if (it == cache.end()) it = cache.emplace(key, F * smoothed_szz(sb, r, depth)).first;
    map.value[i] = it->second;
  }
  const RadialModel model = [&](double r, double d) { return smoothed_szz(sb, r, d); };
  const ForceFit fit = fit_force(map, bin, 0.5 * L, model, depth);
  EXPECT_NEAR(fit.force / F, 1.0, 1e-6);
  const Profile p = circular_profile(map, bin, 0.5 * L);
  EXPECT_NEAR(fwhm(p) / fwhm(model_profile(map, bin, 0.5 * L, model, depth)), 1.0, 1e-6);
  EXPECT_GT(fwhm(p), boussinesq_fwhm(depth));  // smoothing widens
  EXPECT_EQ(fwhm(model_profile(map, bin, 0.5 * L, model, 9.69)), 0.0);  // never falls to half in the box
}

TEST(Metrics, FreeDepthFitRecoversDepthAndForce) {
  const double L = 20.09, depth = 7.3, F = 2.0;
  const ScalarMap map = sample_radial(square_grid(L, 0.2), [&](double r) { return boussinesq_szz(F, r, depth); });
  const ForceFit fit = fit_force_free_depth(map, 0.2, 0.5 * L, point_boussinesq, 3.0, 30.0);
  EXPECT_NEAR(fit.depth, depth, 1e-4);
  EXPECT_NEAR(fit.force, F, 1e-4);
}

TEST(Metrics, RingShapedMapIsTwoPeakWithItsDip) {
  for (double R0 : {1.2, 2.0, 3.0}) {
    // A smooth ring (even in r): f = exp(-(r-R0)^2) + exp(-(r+R0)^2).
    auto f = [&](double r) { return std::exp(-(r - R0) * (r - R0)) + std::exp(-(r + R0) * (r + R0)); };
    const ScalarMap map = sample_radial(square_grid(12.0, 0.05), f);
    const Shape shape = classify_shape(circular_profile(map, 0.1, 6.0));
    EXPECT_EQ(shape.shape, ShapeClass::two_peak) << R0;
    double peak = 0, where = 0;  // the ring's crest, by a fine scan
    for (double r = 0; r < 6; r += 1e-5)
      if (f(r) > peak) peak = f(r), where = r;
    const double dip = 1.0 - f(0) / peak;
    EXPECT_NEAR(shape.dip, dip, 2e-3) << R0;
    EXPECT_NEAR(shape.peak_radius, where, 0.06) << R0;
  }
  // A Gaussian hill is one-peak, with no dip.
  const ScalarMap hill = sample_radial(square_grid(12.0, 0.05), [](double r) { return std::exp(-r * r / 4); });
  const Shape one = classify_shape(circular_profile(hill, 0.1, 6.0));
  EXPECT_EQ(one.shape, ShapeClass::one_peak);
  EXPECT_EQ(one.dip, 0.0);
  // Gaussian FWHM = 2 sqrt(4 ln 2) for exp(-r^2/4).
  EXPECT_NEAR(fwhm(circular_profile(hill, 0.1, 6.0)), 2 * std::sqrt(4 * std::log(2.0)), 1e-5);
}

DisplacementSamples boussinesq_slice(const HalfSpace& h, double z_load, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  DisplacementSamples u;
  for (double x = -5; x <= 5.0001; x += 0.25)
    for (double z = 0; z <= z_load - 0.2; z += 0.25) {
      const Displacement d = boussinesq_displacement(h, x, 0, z_load - z);
      const double scale = h.force / (4 * 3.14159265358979 * h.shear_modulus * (z_load - z + std::abs(x)));
      u.x.push_back(x), u.y.push_back(0), u.z.push_back(z);
      u.ux.push_back(d.x + noise * scale * gauss(rng));
      u.uy.push_back(d.y + noise * scale * gauss(rng));
      u.uz.push_back(d.z + noise * scale * gauss(rng));
    }
  return u;
}

TEST(Metrics, PoissonFitRecoversNuAndG) {
  const double z_load = 9.69;
  for (double nu : {0.0, 0.25, 0.4}) {
    const HalfSpace h{2.0, nu, 3.5};
    const ElasticFit exact = fit_poisson_and_shear(boussinesq_slice(h, z_load, 0.0, 1), h.force, z_load, 1.0);
    EXPECT_NEAR(exact.nu, nu, 1e-10);
    EXPECT_NEAR(exact.shear_modulus / h.shear_modulus, 1.0, 1e-10);
    const ElasticFit noisy = fit_poisson_and_shear(boussinesq_slice(h, z_load, 0.02, 7), h.force, z_load, 1.0);
    EXPECT_NEAR(noisy.nu, nu, 0.01) << nu;
    EXPECT_NEAR(noisy.shear_modulus / h.shear_modulus, 1.0, 0.01) << nu;
    EXPECT_GT(noisy.relative_residual, 1e-3);  // the noise is seen, not fitted away
  }
  // A rigid offset is absorbed when asked for.
  const HalfSpace h{1.0, 0.3, 1.0};
  DisplacementSamples u = boussinesq_slice(h, z_load, 0.0, 1);
  for (double& v : u.uz) v += 0.01;
  const ElasticFit off = fit_poisson_and_shear(u, h.force, z_load, 1.0, true);
  EXPECT_NEAR(off.nu, 0.3, 1e-9);
  EXPECT_NEAR(off.offset_z, 0.01, 1e-10);
  // A field pushing the wrong way has no elastic fit.
  for (double& v : u.uz) v = -v;
  for (double& v : u.ux) v = -v;
  EXPECT_THROW(fit_poisson_and_shear(u, h.force, z_load, 1.0), std::runtime_error);
}

TEST(Metrics, MisfitNorms) {
  const std::vector<double> b = {1, -2, 3, 0.5};
  std::vector<double> a = b;
  for (double& v : a) v *= 1.03;
  const Misfit m = misfit(a, b);
  EXPECT_NEAR(m.relative_l2, 0.03, 1e-14);
  EXPECT_NEAR(m.relative_max, 0.03, 1e-14);
  a = b;
  a[1] += 0.6;  // one point off by 0.6: L2 0.6/sqrt(14.25), max 0.6/3
  const Misfit one = misfit(a, b);
  EXPECT_NEAR(one.relative_l2, 0.6 / std::sqrt(14.25), 1e-14);
  EXPECT_NEAR(one.relative_max, 0.2, 1e-14);
  ScalarMap ma{{0, 1}, {0, 0}, {1, 2}}, mb{{0, 1.1}, {0, 0}, {1, 2}};
  EXPECT_THROW(misfit(ma, mb), std::invalid_argument);
}

TEST(Metrics, LinearRegimeOfAForceSweep) {
  const std::vector<double> applied = {100, 0.01, 0.1, 1, 10, 50};
  const std::vector<double> fitted = {160, 0.0100, 0.101, 0.99, 10.2, 65};
  const LinearRegime lin = linear_regime(applied, fitted, 0.05);
  ASSERT_TRUE(lin.found);
  EXPECT_EQ(lin.count, 4u);
  EXPECT_EQ(lin.force_lo, 0.01);
  EXPECT_EQ(lin.force_hi, 10);
  EXPECT_NEAR(lin.mean_ratio, (1.0 + 1.01 + 0.99 + 1.02) / 4, 1e-12);
  EXPECT_FALSE(linear_regime({1, 2}, {1, 3}, 0.05).found);
}

}  // namespace
}  // namespace cvd::compare

#include "compare/radial_table.hpp"

namespace cvd::compare {
namespace {

TEST(Tables, InterpolationErrorIsFourthOrder) {
  // 1-D: sigma_zz at depth 2 on [0, 6], spacing h and h/2.
  auto f = [](double r) { return boussinesq_szz(1.0, r, 2.0); };
  double previous = 0;
  for (double h : {0.05, 0.025}) {  // 0.025: the spacing the comparison uses
    const RadialTable t(f, 6.0, h);
    double worst = 0;
    for (double r = 0; r <= 6.0; r += 0.0123) worst = std::max(worst, std::abs(t(r) - f(r)));
    EXPECT_LT(worst, 2e-6 * f(0));
    if (previous > 0) {
      EXPECT_GT(previous / worst, 12.0);  // ~16 for fourth order
    }
    previous = worst;
  }
  // 2-D: the in-plane trace over a wall's (r, depth) range.
  const HalfSpace h{1.0, 0.3, 1.0};
  auto g = [&](double r, double zeta) {
    const Stress s = boussinesq_stress(h, r, 0, zeta);
    return 0.5 * (s.xx + s.yy);
  };
  const RadialDepthTable t(g, 3.0, 4.5, 0.5, 6.0, 0.05);
  double worst = 0, scale = 0;
  for (double r = 3.0; r <= 4.5; r += 0.037)
    for (double z = 0.5; z <= 6.0; z += 0.041) {
      worst = std::max(worst, std::abs(t(r, z) - g(r, z)));
      scale = std::max(scale, std::abs(g(r, z)));
    }
  EXPECT_LT(worst, 1e-6 * scale);
  EXPECT_THROW(t(2.0, 1.0), std::out_of_range);
}

}  // namespace
}  // namespace cvd::compare
