// The mixed displacement-pressure formulation (Taylor-Hood Q2-Q1,
// docs/fem.md "Mixed formulation"):
// - the volumetric-deviatoric split and the "auto" rule against their closed
//   forms (isotropic K and G from E and nu, the cubic Voigt averages);
// - on the Boussinesq box (the exact half-space field imposed on the base and
//   the sides, its traction on the top; boussinesq_convergence_test.cpp),
//   at nu = 0.25 the mixed base stress converges at (at least) second order
//   like Q2 and agrees with the displacement Q2 to within their
//   discretisation error;
//   at nu = 0.49 and 0.499 the mixed error stays what it is at nu = 0.25
//   while the displacement Q1 error grows (locking);
// - the preconditioned GMRES solves the same system as the direct solver, and
//   the reactions of a mixed solve carry the load.
#include <gtest/gtest.h>

#include <cmath>

#include "boussinesq.hpp"
#include "dem/config.hpp"
#include "app/fem_box_scene.hpp"
#include "fem/box_problem.hpp"
#include "fem/formulation.hpp"

namespace cvd::fem {
namespace {

using testing::Boussinesq;

TEST(MixedSplit, IsotropicModuliAreTheClosedForms) {
  for (const double nu : {0.0, 0.25, 0.4, 0.499}) {
    const double E = 3.0;
    const Voigt c = cubic_voigt(isotropic_constants(E, nu));
    EXPECT_NEAR(bulk_modulus(c), E / (3 * (1 - 2 * nu)), 1e-12 * bulk_modulus(c));
    EXPECT_NEAR(mean_shear_modulus(c), E / (2 * (1 + nu)), 1e-12 * E);
    EXPECT_NEAR(bulk_modulus(c) / mean_shear_modulus(c), isotropic_bulk_to_shear(nu), 1e-9);
  }
}

TEST(MixedSplit, DeviatoricPartAnnihilatesTheVolumetricStrain) {
  const Voigt c = cubic_voigt({2.0, 1.2, 0.7});
  const Voigt d = deviatoric_stiffness(c);
  EXPECT_NEAR(bulk_modulus(c), (2.0 + 2 * 1.2) / 3, 1e-14);
  EXPECT_NEAR(mean_shear_modulus(c), (2.0 - 1.2 + 3 * 0.7) / 5, 1e-14);  // Voigt average
  for (int a = 0; a < 6; ++a) EXPECT_NEAR(d[a][0] + d[a][1] + d[a][2], 0.0, 1e-14);  // C_dev : I = 0
  // C = C_dev + K I (x) I entry by entry.
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      EXPECT_NEAR(d[i][j] + (i < 3 && j < 3 ? bulk_modulus(c) : 0.0), c[i][j], 1e-14);
  // A stiffness for which C : I is not a multiple of I cannot be split.
  Voigt skew = c;
  skew[0][0] += 0.5;
  EXPECT_THROW(deviatoric_stiffness(skew), MaterialError);
}

TEST(MixedSplit, AutoGoesMixedAboveTheBulkToShearOfNuPointThree) {
  auto chosen = [](const CubicConstants& k) { return resolved_formulation(Formulation::automatic, cubic_voigt(k)); };
  EXPECT_EQ(chosen(isotropic_constants(1, 0.25)), Formulation::displacement);
  EXPECT_EQ(chosen(isotropic_constants(1, 0.3)), Formulation::displacement);
  EXPECT_EQ(chosen(isotropic_constants(1, 0.301)), Formulation::mixed);
  EXPECT_EQ(chosen(isotropic_constants(1, 0.49)), Formulation::mixed);
  // The frictionless FCC network (k_t = 0): K = 4A k_n/3, G = 4A k_n/5, K/G = 5/3.
  EXPECT_EQ(chosen(lattice_constants(1e5, 0, 1)), Formulation::displacement);
  // A cubic solid with K/G = 2.5: C11 = 3.5, C12 = 2, C44 = 1 gives K = 2.5, G = 1.
  EXPECT_EQ(chosen({3.5, 2.0, 1.0}), Formulation::mixed);
  EXPECT_EQ(resolved_formulation(Formulation::displacement, cubic_voigt(isotropic_constants(1, 0.49))),
            Formulation::displacement);
  EXPECT_EQ(resolved_formulation(Formulation::mixed, cubic_voigt(isotropic_constants(1, 0.1))), Formulation::mixed);
}

// --------------------------------------------------------------------------
// The Boussinesq box: 4 x 4 x 2, the load 1 above its top.
struct BaseField {
  std::vector<double> szz;  // compression positive, at the sample points
  double error = 0;         // RMS of (FEM - exact) over the points, relative to the exact peak
};

BaseField boussinesq_base(double nu, Formulation formulation, int degree, double h) {
  const Boussinesq exact{1.0, 1.0, nu, 3.0};
  ElasticProblem p;
  p.box = {4.0, 4.0, 2.0};
  p.stiffness = cubic_voigt(isotropic_constants(exact.E, exact.nu));
  p.degree = degree;
  p.formulation = formulation;
  for (const unsigned id : support_boundaries) p.faces[id] = FaceCondition::prescribed;
  p.prescribed_displacement = [exact](const Vec3& x) { return exact.displacement(x); };
  p.top_traction = [exact](const Vec3& x) {
    const auto s = exact.stress(x);
    return Vec3{s[0][2], s[1][2], s[2][2]};
  };
  p.mesh.source = MeshSource::dealii;
  p.mesh.element_size = p.mesh.load_element_size = h;
  p.solver.kind = Solver::cg_amg;  // the iterative path of each formulation
  p.solver.tolerance = 1e-11;
  ElasticBox box(p);
  box.run();
  std::vector<Vec3> points;  // not mesh nodes
  const int n = 15;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) points.push_back({-1.9 + 3.8 * i / (n - 1), -1.83 + 3.66 * j / (n - 1), 0.0});
  const auto s = box.stress_at(points);
  BaseField out;
  double sum = 0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    out.szz.push_back(s[k][2]);
    const double e = s[k][2] - exact.sigma_zz(points[k]);
    sum += e * e;
  }
  out.error = std::sqrt(sum / points.size()) / exact.sigma_zz({0, 0, 0});
  const auto& r = box.report();
  std::printf("nu=%-6g %-12s %-5s h=%-5g dofs=%7ld it=%4d base s_zz error %.3e\n", nu, r.formulation.c_str(),
              r.elements.c_str(), h, r.cycles.back().dofs, r.cycles.back().iterations, out.error);
  return out;
}

double rms_difference(const BaseField& a, const BaseField& b) {
  double sum = 0, peak = 0;
  for (std::size_t k = 0; k < a.szz.size(); ++k) {
    sum += (a.szz[k] - b.szz[k]) * (a.szz[k] - b.szz[k]);
    peak = std::max(peak, std::abs(b.szz[k]));
  }
  return std::sqrt(sum / a.szz.size()) / peak;
}

TEST(MixedBoussinesq, AtNuQuarterItConvergesLikeQ2AndAgreesWithTheDisplacementSolution) {
  const std::vector<double> h{1.0, 0.5, 0.25};
  std::vector<BaseField> mixed, q2;
  for (const double hk : h) {
    mixed.push_back(boussinesq_base(0.25, Formulation::mixed, 2, hk));
    q2.push_back(boussinesq_base(0.25, Formulation::displacement, 2, hk));
  }
  // At least the displacement Q2's second order (the pressure, Q1, is
  // sampled at points that are not nodes: it may do better there).
  const double rate = std::log(mixed[1].error / mixed[2].error) / std::log(h[1] / h[2]);
  const double q2_rate = std::log(q2[1].error / q2[2].error) / std::log(h[1] / h[2]);
  std::printf("observed rates: mixed %.3f, displacement Q2 %.3f\n", rate, q2_rate);
  EXPECT_GT(rate, 1.7);
  EXPECT_NEAR(q2_rate, 2.0, 0.3);
  for (std::size_t k = 0; k < h.size(); ++k) {
    const double diff = rms_difference(mixed[k], q2[k]);
    std::printf("h=%g: mixed - Q2 displacement %.3e (errors %.3e, %.3e)\n", h[k], diff, mixed[k].error, q2[k].error);
    // The two differ by no more than they differ from the exact field.
    EXPECT_LT(diff, 2 * std::max(mixed[k].error, q2[k].error));
    if (k > 0) {
      EXPECT_LT(diff, rms_difference(mixed[k - 1], q2[k - 1]));
    }
  }
}

TEST(MixedBoussinesq, NearIncompressibleItDoesNotLockWhileQ1Does) {
  const double h = 0.5;
  const double mixed_quarter = boussinesq_base(0.25, Formulation::mixed, 2, h).error;
  const double q1_quarter = boussinesq_base(0.25, Formulation::displacement, 1, h / 2).error;
  for (const double nu : {0.49, 0.499}) {
    SCOPED_TRACE(nu);
    const BaseField coarse = boussinesq_base(nu, Formulation::mixed, 2, 2 * h);
    const BaseField mixed = boussinesq_base(nu, Formulation::mixed, 2, h);
    const BaseField q1 = boussinesq_base(nu, Formulation::displacement, 1, h / 2);  // about as many DOFs
    // Mixed: second-order convergence toward the exact field, and an error
    // no larger than at nu = 0.25 (robust in nu).
    const double rate = std::log(coarse.error / mixed.error) / std::log(2.0);
    std::printf("nu=%g: mixed rate %.3f; errors mixed %.3e (nu=0.25: %.3e), Q1 %.3e (nu=0.25: %.3e)\n", nu, rate,
                mixed.error, mixed_quarter, q1.error, q1_quarter);
    EXPECT_GT(rate, 1.6);
    EXPECT_LT(mixed.error, 1.5 * mixed_quarter);
    // Q1 on the same DOF budget: its error grows with nu (locking) and is
    // well above the mixed one.
    EXPECT_GT(q1.error, 2 * q1_quarter);
    EXPECT_GT(q1.error, 4 * mixed.error);
  }
}

// --------------------------------------------------------------------------
// A scene's box (bonded base, sliding sides, the disc load) in the mixed
// formulation.
dem::DemConfig small_scene() {
  dem::DemConfig d;
  d.box = {3, 3, 5};
  d.load.force = 2.5;
  for (auto& w : d.wall) w.mu = 0;
  d.wall[static_cast<int>(dem::Wall::base)].mu = 1;
  return d;
}

struct MixedRun {
  SolveReport report;
  std::vector<Stress6> stress;
};

MixedRun solve_scene(Solver solver, double nu) {
  FemConfig f;
  f.poisson_ratio = nu;
  f.formulation = Formulation::mixed;
  f.mesh = MeshSource::dealii;
  f.element_size = 1.5;
  f.load_element_size = 0.75;
  f.solver = solver;
  f.tolerance = 1e-12;
  std::vector<std::string> warnings;
  ElasticBox box(box_problem(app::fem_box_scene(small_scene()), f, "", warnings));
  box.run();
  std::vector<Vec3> points;
  for (int i = 0; i < 7; ++i) points.push_back({-0.9 + 0.3 * i, 0.2 - 0.1 * i, 0.05 + 0.45 * i});
  return {box.report(), box.stress_at(points)};
}

TEST(MixedScene, BlockPreconditionedGmresSolvesTheSystemTheDirectSolverSolves) {
  for (const double nu : {0.499}) {  // the hardest case for the preconditioner
    SCOPED_TRACE(nu);
    const MixedRun gmres = solve_scene(Solver::cg_amg, nu), direct = solve_scene(Solver::direct, nu);
    EXPECT_EQ(gmres.report.solver, "gmres-block");
    EXPECT_EQ(direct.report.solver, "direct");
    EXPECT_EQ(gmres.report.elements, "Q2-Q1");
    EXPECT_GT(gmres.report.cycles.back().iterations, 0);
    std::printf("nu=%g: %ld DOFs, GMRES %d iterations\n", nu, gmres.report.cycles.back().dofs,
                gmres.report.cycles.back().iterations);
    double scale = 0, diff = 0;
    for (std::size_t k = 0; k < gmres.stress.size(); ++k)
      for (int c = 0; c < 6; ++c) {
        scale = std::max(scale, std::abs(direct.stress[k][c]));
        diff = std::max(diff, std::abs(gmres.stress[k][c] - direct.stress[k][c]));
      }
    EXPECT_GT(scale, 0);
    EXPECT_LT(diff, 1e-8 * scale);
    // Force balance: the momentum rows' residual at the supports carries F_app.
    Vec3 sum{};
    for (const unsigned id : support_boundaries)
      for (int c = 0; c < 3; ++c) sum[c] += gmres.report.reaction[id][c];
    EXPECT_NEAR(sum[2], 2.5, 1e-8 * 2.5);
    EXPECT_NEAR(sum[0], 0.0, 1e-8 * 2.5);
    EXPECT_NEAR(sum[1], 0.0, 1e-8 * 2.5);
  }
}

}  // namespace
}  // namespace cvd::fem
