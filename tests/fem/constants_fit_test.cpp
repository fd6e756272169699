// Constants fitted in the box (docs/comparison.md "Fitted constants"): an
// FEM field of the box itself, with known constants, is the target; the fit
// solves the same box for each candidate and must give the constants back.
// The target is measured as the comparison measures the DEM: the base
// reactions smoothed with the DEM base-force kernel (omega = 1 d, cutoff 3)
// on the default 0.1 d base grid, and the central-slice displacements on a
// 0.1 d grid outside 1 d of the load point.
#include <gtest/gtest.h>

#include <cmath>
#include <array>
#include <cstdint>

#include "compare/base_force_smoothing.hpp"
#include "compare/constants_fit.hpp"
#include "dem/config.hpp"
#include "app/fem_box_scene.hpp"
#include "fem/box_problem.hpp"

namespace cvd::fem {
namespace {

dem::DemConfig frictionless_box() {
  dem::DemConfig d;
  d.box = {4, 4, 6};
  d.contact.mu = 0;
  for (auto& w : d.wall) w.mu = 0;
  return d;
}

// The base grid and the slice grid of the comparison (0.1 d).
struct Sampling {
  BoxSize box;
  compare::ScalarMap base_points;
  PlanarGrid slice;
  std::vector<bool> slice_used;
};

Sampling sampling_of(const BoxSize& box) {
  Sampling s{box, {}, {}, {}};
  const int nx = static_cast<int>(std::lround(box.lx / 0.1)), ny = static_cast<int>(std::lround(box.ly / 0.1));
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      s.base_points.x.push_back(-0.5 * box.lx + i * box.lx / nx);
      s.base_points.y.push_back(-0.5 * box.ly + j * box.ly / ny);
      s.base_points.value.push_back(0);
    }
  const int nz = static_cast<int>(std::lround(box.height / 0.1));
  s.slice = {{-0.5 * box.lx, 0, 0}, {box.lx / nx, 0, 0}, {0, 0, box.height / nz}, nx + 1, nz + 1};
  for (int k = 0; k <= nz; ++k)
    for (int i = 0; i <= nx; ++i) {
      const double x = -0.5 * box.lx + i * box.lx / nx, z = k * box.height / nz;
      s.slice_used.push_back(std::hypot(x, z - box.height) > 1.0);
    }
  return s;
}

compare::FitResponse respond(const dem::DemConfig& dem, const FemConfig& f, const Sampling& s) {
  std::vector<std::string> warnings;
  ElasticProblem p = box_problem(app::fem_box_scene(dem), f, "", warnings);
  ElasticBox box(p);
  box.run();
  compare::PointForces reactions;
  for (const BaseTraction& n : box.base_traction()) {
    reactions.x.push_back(n.x);
    reactions.y.push_back(n.y);
    reactions.f.push_back(n.force_z);
  }
  const compare::PlaneKernel kernel{1.0, 3.0, -0.5 * s.box.lx, 0.5 * s.box.lx, -0.5 * s.box.ly, 0.5 * s.box.ly};
  compare::FitResponse r;
  r.base = compare::smooth_point_forces(s.base_points, reactions, kernel).value;
  const GridSample g = box.sample_grid(s.slice);
  for (std::size_t i = 0; i < g.displacement.size(); ++i)
    if (s.slice_used[i]) {
      r.displacement.push_back(g.displacement[i][0]);
      r.displacement.push_back(g.displacement[i][2]);
    }
  return r;
}

FemConfig isotropic(double E, double nu) {
  FemConfig f;
  f.material = Material::isotropic;
  f.youngs_modulus = E;
  f.poisson_ratio = nu;
  f.mesh = MeshSource::dealii;
  f.element_size = 0.8;
  f.load_element_size = 0.25;
  return f;
}

TEST(ConstantsFit, IsotropicNuOfAnFemFieldIsRecovered) {
  const dem::DemConfig dem = frictionless_box();
  const Sampling s = sampling_of(app::fem_box_scene(dem).box);
  const double E = 3.0e4, nu = 0.25;
  const compare::FitResponse truth = respond(dem, isotropic(E, nu), s);
  const compare::FitTarget target{truth.base, truth.displacement};
  int solves = 0;
  const compare::OneRatioFit fit = compare::fit_one_ratio(
      [&](double candidate) {
        ++solves;
        return respond(dem, isotropic(1.0, candidate), s);
      },
      target, 0.0, 0.45, 7, 1e-3);
  EXPECT_NEAR(fit.best, nu, 0.01);
  EXPECT_NEAR(fit.at_best.scale, E, 0.01 * E);  // E in closed form from the displacements
  EXPECT_LT(fit.at_best.misfit, 1e-2);
  EXPECT_LE(fit.within_10_percent_lo, fit.best);
  EXPECT_GE(fit.within_10_percent_hi, fit.best);
  EXPECT_GT(fit.curvature, 0);
  EXPECT_EQ(static_cast<int>(fit.solves.size()), solves);
  RecordProperty("solves", solves);
  std::printf("nu = %.5f (true 0.25), E = %.6g (true %.6g), misfit %.3g, within +10%%: [%.4f, %.4f], "
              "curvature of misfit^2 %.4g, %d solves\n",
              fit.best, fit.at_best.scale, E, fit.at_best.misfit, fit.within_10_percent_lo,
              fit.within_10_percent_hi, fit.curvature, solves);

  // Noise of 2 % of the field's rms on every datum (a fixed 64-bit LCG, Box-Muller
  // on its raw bits): the estimate stays inside the range the noisy fit reports.
  std::uint64_t state = 12345;
  auto uniform = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (static_cast<double>(state >> 11) + 0.5) / 9007199254740992.0;
  };
  auto add_noise = [&](std::vector<double>& v) {
    double rms = 0;
    for (double x : v) rms += x * x;
    rms = std::sqrt(rms / v.size());
    for (double& x : v)
      x += 0.02 * rms * std::sqrt(-2 * std::log(uniform())) * std::cos(2 * std::acos(-1.0) * uniform());
  };
  compare::FitTarget noisy = target;
  add_noise(noisy.base);
  add_noise(noisy.displacement);
  const compare::OneRatioFit n = compare::fit_one_ratio(
      [&](double candidate) { return respond(dem, isotropic(1.0, candidate), s); }, noisy, 0.0, 0.45, 7, 1e-3);
  std::printf("with 2%% noise: nu = %.5f, within +10%%: [%.4f, %.4f], misfit %.3g\n", n.best,
              n.within_10_percent_lo, n.within_10_percent_hi, n.at_best.misfit);
  EXPECT_GE(nu, n.within_10_percent_lo);
  EXPECT_LE(nu, n.within_10_percent_hi);
  EXPECT_NEAR(n.best, nu, 0.03);
}

FemConfig in_formulation(FemConfig f, Formulation formulation) {
  f.formulation = formulation;
  return f;
}

// The locking check (docs/comparison.md "Locking check"): a nearly
// incompressible solid (nu = 0.45) solved in the mixed formulation, which
// does not lock, is the target. The fit solves every candidate in Q1, which
// locks there, so its best misfit stays well above zero; the check re-solves
// that best in the mixed formulation, and its polish (Levenberg-Marquardt in
// the mixed formulation from the Q1 best) must find the target's nu again.
// Independent reference: the target's own nu; the mixed formulation's
// accuracy at nu = 0.45 is checked against the Boussinesq box in
// tests/fem/mixed_test.cpp.
TEST(ConstantsFit, LockingCheckOfANearlyIncompressibleFieldRecoversNuInTheMixedFormulation) {
  const dem::DemConfig dem = frictionless_box();
  const Sampling s = sampling_of(app::fem_box_scene(dem).box);
  const double E = 3.0e4, nu = 0.45;
  const compare::FitResponse truth = respond(dem, in_formulation(isotropic(E, nu), Formulation::mixed), s);
  const compare::FitTarget target{truth.base, truth.displacement};
  const compare::OneRatioFit q1 = compare::fit_one_ratio(
      [&](double candidate) {
        return respond(dem, in_formulation(isotropic(1.0, candidate), Formulation::displacement), s);
      },
      target, 0.0, 0.45, 7, 1e-3);
  int mixed_solves = 0;
  const compare::RatiosResponse mixed = [&](const std::vector<double>& q) {
    ++mixed_solves;
    return respond(dem, in_formulation(isotropic(1.0, q[0]), Formulation::mixed), s);
  };
  auto admissible = [](const std::vector<double>& q) { return q[0] >= 0 && q[0] <= 0.499; };
  const std::vector<std::array<double, 2>> range{{q1.within_10_percent_lo, q1.within_10_percent_hi}};
  const compare::DiscretisationCheck check =
      compare::check_discretisation(mixed, target, {q1.best}, q1.at_best, range, admissible, 0);
  EXPECT_EQ(check.solves, 1);
  EXPECT_EQ(mixed_solves, 1);
  const compare::DiscretisationCheck polished =
      compare::check_discretisation(mixed, target, {q1.best}, q1.at_best, range, admissible, 12);
  std::printf("Q1 fit: nu = %.5f, misfit %.4g, within +10%%: [%.4f, %.4f]; mixed at the Q1 best: misfit %.4g; "
              "polished: nu = %.5f, misfit %.3g, E = %.6g (true %.6g), %d mixed solves, status %d\n",
              q1.best, q1.at_best.misfit, q1.within_10_percent_lo, q1.within_10_percent_hi, check.checked.misfit,
              polished.polished[0], polished.at_polished.misfit, polished.at_polished.scale, E, polished.solves,
              polished.optimiser_status);
  // Q1 cannot reproduce the mixed field: its best misfit is far from zero.
  EXPECT_GT(q1.at_best.misfit, 0.02);
  EXPECT_LT(check.checked.misfit, q1.at_best.misfit);
  EXPECT_DOUBLE_EQ(polished.checked.misfit, check.checked.misfit);
  EXPECT_LT(polished.at_polished.misfit, check.checked.misfit);
  EXPECT_LT(polished.at_polished.misfit, 1e-2);
  EXPECT_NEAR(polished.polished[0], nu, 0.01);
  EXPECT_NEAR(polished.at_polished.scale, E, 0.02 * E);
  EXPECT_LE(polished.solves, 12);
  EXPECT_TRUE(polished.discretisation_limited);
}

FemConfig cubic(double c11, double r12, double r44) {
  FemConfig f = isotropic(1, 0.25);
  f.material = Material::cubic;
  f.c11 = c11;
  f.c12 = r12 * c11;
  f.c44 = r44 * c11;
  return f;
}

// The frictionless lattice's solid (C12 = C44 = C11 / 2, Zener ratio 2) as
// the target; the scan's grid (0.15, 0.45, 0.75) misses it on purpose.
TEST(ConstantsFit, CubicRatiosOfAZenerTwoFieldAreRecovered) {
  const dem::DemConfig dem = frictionless_box();
  const Sampling s = sampling_of(app::fem_box_scene(dem).box);
  const double c11 = 2.0e4;
  const compare::FitResponse truth = respond(dem, cubic(c11, 0.5, 0.5), s);
  const compare::FitTarget target{truth.base, truth.displacement};
  // Positive definite: C11 - C12 > 0, C11 + 2 C12 > 0, C44 > 0.
  auto admissible = [](const std::array<double, 2>& q) { return q[0] > -0.49 && q[0] < 0.99 && q[1] > 0.01; };
  const compare::TwoRatioFit fit = compare::fit_two_ratios(
      [&](const std::array<double, 2>& q) { return respond(dem, cubic(1.0, q[0], q[1]), s); }, target, admissible,
      {0.15, 0.15}, {0.75, 0.75}, 3);
  const double zener = 2 * fit.best[1] / (1 - fit.best[0]);
  std::printf("C12/C11 = %.5f, C44/C11 = %.5f (true 0.5, 0.5), Zener %.4f, C11 = %.6g (true %.6g), misfit %.3g, "
              "+10%% half-ranges %.3g, %.3g, %d solves, status %d\n",
              fit.best[0], fit.best[1], zener, fit.at_best.scale, c11, fit.at_best.misfit,
              fit.within_10_percent_half_range[0], fit.within_10_percent_half_range[1], fit.solves,
              fit.optimiser_status);
  EXPECT_NEAR(fit.best[0], 0.5, 0.02 * 0.5);
  EXPECT_NEAR(fit.best[1], 0.5, 0.02 * 0.5);
  EXPECT_NEAR(zener, 2.0, 0.02 * 2);
  EXPECT_NEAR(fit.at_best.scale, c11, 0.02 * c11);
  EXPECT_GT(fit.curvature[0][0], 0);
  EXPECT_GT(fit.curvature[1][1], 0);
}

}  // namespace
}  // namespace cvd::fem
