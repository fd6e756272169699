// fem.accuracy and its error model (fem/accuracy.hpp): the sizes the model
// chooses meet the requested base-peak accuracy against the analytic bonded
// layer under the same disc (compare/layer.hpp's transfer function K(s),
// Hankel integral by Simpson's rule here), on the box the model was measured
// on (40 d, 14 layers) and one half its size (20 d side, 7 layers, walls at
// 2.1 H), for Q2 and Q1; the scene key maps a request to the sizes of the documented model
// (its constants written out again here), refuses what contradicts it, and
// the mesh it picks has the unknowns deal.II counts; the model's arithmetic.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "app/errors.hpp"
#include "app/fem_box_scene.hpp"
#include "app/scene.hpp"
#include "compare/layer.hpp"
#include "dem/derived.hpp"
#include "fem/accuracy.hpp"
#include "fem/box_problem.hpp"
#include "fem/mesh_count.hpp"

namespace cvd::fem {
namespace {

constexpr double pi = 3.14159265358979323846;

// sigma_zz on the axis at the base of the bonded layer of thickness H under
// a uniform disc of radius a and force F (compression positive):
//   F / (2 pi H^2) int_0^inf s K(s) 2 J1(s a/H) / (s a/H) ds.
double bonded_layer_axis_szz(double H, double nu, double a, double F) {
  const int n = 24000;  // K(s) < 2 (1 + s) e^-s: nothing past s = 60 counts
  const double top = 60, h = top / n;
  auto f = [&](double s) {
    const double x = s * a / H;
    const double disc = x < 1e-8 ? 1.0 : 2 * std::cyl_bessel_j(1.0, x) / x;
    return s * compare::base_transfer_bonded(s, nu) * disc;
  };
  double sum = f(0) + f(top);
  for (int k = 1; k < n; ++k) sum += (k % 2 ? 4 : 2) * f(k * h);
  return F / (2 * pi * H * H) * sum * h / 3;
}

struct AccuracyRun {
  double error = 0, predicted = 0;
  long dofs = 0;
  double counted_dofs = 0;  // fem/mesh_count.hpp's count for the same mesh
  int degree = 0;
};

// The box of these tests, its walls bonded (mu > 0), deal.II's generator.
constexpr const char* bonded_box = "[box]\nn = 14\nlayers = 7\n[walls]\nmu = 1\n[fem]\nmesh = \"dealii\"\n";

AccuracyRun solve(const FemConfig& f, const dem::DemConfig& d) {
  const BoxScene scene = app::fem_box_scene(d);
  std::vector<std::string> warnings;
  ElasticProblem p = box_problem(scene, f, "", warnings);
  ElasticBox box(p);
  box.run();
  const double fem = box.stress_at({{0, 0, 0}})[0][2];
  const double layer = bonded_layer_axis_szz(scene.box.height, f.poisson_ratio, f.load_radius, scene.load_force);
  const double counted = box_mesh_unknowns(box_mesh_cells(f, scene.box.lx, scene.box.ly, scene.box.height),
                                           p.degree, p.formulation == Formulation::mixed, f.global_refinements);
  return {fem / layer - 1, f.accuracy.predicted_error, box.report().cycles.back().dofs, counted, p.degree};
}

// The sizes of the model for `degree`, set by hand (no scene key can force
// the degree beside fem.accuracy).
AccuracyRun solve_with_model(int degree, double accuracy) {
  const app::Scene s = app::parse_scene_string(bonded_box, "box.toml");
  FemConfig f = s.fem;
  f.degree = degree;
  f.formulation = Formulation::displacement;
  const BoxScene scene = app::fem_box_scene(s.dem);
  const AccuracySizes a =
      sizes_for_accuracy(accuracy, base_peak_error_model(degree == 2), scene.box.height);
  f.element_size = a.element_size;
  f.load_element_size = a.load_element_size;
  f.vertical_element_size = a.vertical_element_size;
  f.accuracy.predicted_error = a.predicted_error;
  return solve(f, s.dem);
}

// The scene key: the parser chooses the element and the sizes.
AccuracyRun solve_scene_with_accuracy(double accuracy, const std::string& box = bonded_box) {
  const app::Scene s = app::parse_scene_string(box + "accuracy = " + std::to_string(accuracy) + "\n", "accuracy.toml");
  return solve(s.fem, s.dem);
}

TEST(FemAccuracy, SceneKeyMeetsTheRequestAgainstTheBondedLayer) {
  const AccuracyRun r = solve_scene_with_accuracy(0.01);
  std::printf("fem.accuracy = 0.01: Q%d, %ld DOFs, base peak %+.4f against the layer (model %.4f)\n", r.degree,
              r.dofs, r.error, r.predicted);
  EXPECT_EQ(r.degree, 2);
  EXPECT_LE(std::abs(r.error), 0.01);
  EXPECT_NEAR(r.predicted, 0.01, 1e-12);
  EXPECT_EQ(r.counted_dofs, static_cast<double>(r.dofs));  // the count is deal.II's
}

// The box the model was measured on (40 d, 14 layers, bonded), at 1 % and
// 2 %. (On the 20 d box 2 % is missed: bench/fem/RESULTS.md "Error model".)
TEST(FemAccuracy, SceneKeyMeetsTheRequestOnTheMeasuredBox) {
  for (const double accuracy : {0.01, 0.02}) {
    const AccuracyRun r = solve_scene_with_accuracy(
        accuracy, "[box]\nn = 28\n[walls]\nmu = 1\n[fem]\nmesh = \"dealii\"\n");
    std::printf("40 d box, fem.accuracy = %.2f: Q%d, %ld DOFs, base peak %+.4f against the layer\n", accuracy,
                r.degree, r.dofs, r.error);
    EXPECT_LE(std::abs(r.error), accuracy);
    EXPECT_EQ(r.counted_dofs, static_cast<double>(r.dofs));
  }
}

TEST(FemAccuracy, Q1MeetsTheRequestAgainstTheBondedLayer) {
  const AccuracyRun r = solve_with_model(1, 0.09);
  std::printf("Q1, accuracy 0.09: %ld DOFs, base peak %+.4f against the layer (model %.4f)\n", r.dofs, r.error,
              r.predicted);
  EXPECT_LE(std::abs(r.error), 0.09);
  EXPECT_EQ(r.counted_dofs, static_cast<double>(r.dofs));
}

// The documented model (docs/fem.md "Error model"), written out again:
// Q2 e = max(0.45 %, 6.0e-4 s^2.9) on 1 <= s <= 4, Q1 e = 0.102 s^0.38 on
// 0.25 <= s <= 1; element_size 0.8256 H s, load_element_size 0.0516 H s,
// vertical_element_size H s / 12.
struct Documented {
  double scale, predicted;
  bool limited;
};
Documented documented_q2(double accuracy) {
  const double s = std::pow(accuracy / 6.0e-4, 1 / 2.9);
  if (accuracy < 0.0045 || s < 1) return {1, 0.0045, true};
  if (s > 4) return {4, 6.0e-4 * std::pow(4.0, 2.9), true};
  return {s, accuracy, false};
}

void expect_documented_sizes(const FemConfig& f, double H, const Documented& d) {
  EXPECT_NEAR(f.accuracy.scale, d.scale, 1e-9 * d.scale);
  EXPECT_NEAR(f.accuracy.predicted_error, d.predicted, 1e-9 * d.predicted);
  EXPECT_EQ(f.accuracy.limited, d.limited);
  EXPECT_NEAR(f.element_size, 0.8256 * H * d.scale, 1e-9);
  EXPECT_NEAR(f.load_element_size, 0.0516 * H * d.scale, 1e-12);
  EXPECT_NEAR(f.vertical_element_size, H / 12 * d.scale, 1e-12);
}

TEST(FemAccuracy, SceneKeyTakesTheDocumentedSizes) {
  // Requests Q1 cannot meet (its finest measured mesh gives 6 %), and a
  // loose one in the mixed formulation (Q2-Q1, so the Q2 model).
  for (const double accuracy : {0.006, 0.01, 0.02, 0.001, 0.2}) {
    SCOPED_TRACE(accuracy);
    const std::string formulation = accuracy > 0.05 ? "formulation = \"mixed\"\n" : "";
    const app::Scene s = app::parse_scene_string(
        "[box]\nn = 14\nlayers = 7\n[fem]\n" + formulation + "accuracy = " + std::to_string(accuracy) + "\n",
        "a.toml");
    const double H = dem::derive(s.dem).top_height;
    EXPECT_EQ(s.fem.degree, 2);
    EXPECT_DOUBLE_EQ(s.fem.accuracy.requested, accuracy);
    expect_documented_sizes(s.fem, H, documented_q2(accuracy));
  }
  // The mixed formulation (here chosen by "auto" at nu = 0.4) is Q2-Q1 on
  // Q2's model; the load element does not follow the load radius.
  const app::Scene mixed = app::parse_scene_string(
      "[box]\nn = 14\nlayers = 7\n[fem]\nnu = 0.4\nload_radius = 0.7\naccuracy = 0.01\n", "m.toml");
  EXPECT_EQ(mixed.fem.degree, 2);
  expect_documented_sizes(mixed.fem, dem::derive(mixed.dem).top_height, documented_q2(0.01));
  // Absent: the scene's sizes, nothing recorded, and the resolved scene says nothing of it.
  const app::Scene plain = app::parse_scene_string("[box]\nn = 14\nlayers = 7\n", "p.toml");
  EXPECT_EQ(plain.fem.accuracy.requested, 0);
  EXPECT_DOUBLE_EQ(plain.fem.element_size, 1.0);
  EXPECT_EQ(app::resolved_scene_toml(plain).find("accuracy"), std::string::npos);
}

// Of Q1 and Q2 the element whose mesh meets the request with fewer
// unknowns: a loose request (9 %) is met by Q2's coarsest measured mesh and
// by Q1 at s = 0.72; the choice is the smaller count (here Q2's).
TEST(FemAccuracy, SceneKeyChoosesTheElementWithFewerUnknowns) {
  const app::Scene s = app::parse_scene_string("[box]\nn = 14\nlayers = 7\n[fem]\naccuracy = 0.09\n", "l.toml");
  const auto d = dem::derive(s.dem);
  auto unknowns = [&](int degree) {
    FemConfig f = s.fem;
    const AccuracySizes a = sizes_for_accuracy(0.09, base_peak_error_model(degree == 2), d.top_height);
    f.element_size = a.element_size;
    f.load_element_size = a.load_element_size;
    f.vertical_element_size = a.vertical_element_size;
    return box_mesh_unknowns(box_mesh_cells(f, d.lx, d.ly, d.top_height), degree, false, 0);
  };
  const double q1 = unknowns(1), q2 = unknowns(2);
  std::printf("accuracy 0.09 on the 20 d box: Q1 %.0f, Q2 %.0f unknowns; chosen Q%d\n", q1, q2, s.fem.degree);
  EXPECT_EQ(s.fem.degree, q1 < q2 ? 1 : 2);
  // The mixed formulation never takes Q1.
  const app::Scene m = app::parse_scene_string(
      "[box]\nn = 14\nlayers = 7\n[fem]\nformulation = \"mixed\"\naccuracy = 0.09\n", "lm.toml");
  EXPECT_EQ(m.fem.degree, 2);
}

// A scene gives either fem.accuracy or the keys it chooses; the request is
// a relative error in (0, 1). Each refusal names the file, the line, the key.
TEST(FemAccuracy, ContradictionsAndBadRequestsAreRefusedNamingTheKey) {
  for (const char* key : {"degree", "element_size", "load_element_size", "vertical_element_size",
                          "global_refinements", "load_refinements", "adaptive_cycles"}) {
    SCOPED_TRACE(key);
    const std::string text = std::string("[fem]\naccuracy = 0.01\n") + key + " = 1\n";
    try {
      app::parse_scene_string(text, "c.toml");
      ADD_FAILURE() << "accepted";
    } catch (const app::SceneError& e) {
      EXPECT_EQ(e.line(), 3);
      EXPECT_EQ(e.key(), std::string("fem.") + key);
      EXPECT_NE(std::string(e.what()).find("contradicts fem.accuracy (line 2)"), std::string::npos) << e.what();
    }
  }
  for (const char* value : {"0", "-0.01", "1", "2.5"}) {
    SCOPED_TRACE(value);
    try {
      app::parse_scene_string(std::string("[fem]\n\naccuracy = ") + value + "\n", "r.toml");
      ADD_FAILURE() << "accepted";
    } catch (const app::SceneError& e) {
      EXPECT_EQ(e.line(), 3);
      EXPECT_EQ(e.key(), "fem.accuracy");
    }
  }
}

// Where "auto" would go mixed, a forced displacement formulation locks and
// the model's prediction does not hold: said at parse time.
TEST(FemAccuracy, LockingDisplacementFormulationIsWarnedOf) {
  const app::Scene locked = app::parse_scene_string(
      "[fem]\nnu = 0.4\nformulation = \"displacement\"\naccuracy = 0.01\n", "w.toml");
  ASSERT_EQ(locked.warnings.size(), 1u);
  EXPECT_NE(locked.warnings[0].find("w.toml:4: fem.accuracy's error model holds where"), std::string::npos)
      << locked.warnings[0];
  EXPECT_TRUE(app::parse_scene_string("[fem]\nnu = 0.4\naccuracy = 0.01\n", "m.toml").warnings.empty());
  EXPECT_TRUE(app::parse_scene_string("[fem]\nformulation = \"displacement\"\naccuracy = 0.01\n", "d.toml")
                  .warnings.empty());
}

// The resolved scene keeps the request, not the sizes: it parses back to
// the same choice.
TEST(FemAccuracy, ResolvedSceneParsesBackToTheSameChoice) {
  const app::Scene s = app::parse_scene_string("[box]\nn = 14\nlayers = 7\n[fem]\naccuracy = 0.015\n", "r.toml");
  const std::string resolved = app::resolved_scene_toml(s);
  EXPECT_EQ(resolved.find("element_size"), std::string::npos) << resolved;
  const app::Scene back = app::parse_scene_string(resolved, "back.toml");
  EXPECT_EQ(back.fem.degree, s.fem.degree);
  EXPECT_DOUBLE_EQ(back.fem.element_size, s.fem.element_size);
  EXPECT_DOUBLE_EQ(back.fem.load_element_size, s.fem.load_element_size);
  EXPECT_DOUBLE_EQ(back.fem.vertical_element_size, s.fem.vertical_element_size);
  EXPECT_EQ(app::scene_content(resolved), app::scene_content(app::resolved_scene_toml(back)));
}

TEST(FemAccuracy, ModelArithmetic) {
  const ErrorModel q2 = base_peak_error_model(true);
  const double H = 9.69;
  // The scale solves C s^p = accuracy inside the measured range.
  const AccuracySizes one = sizes_for_accuracy(0.01, q2, H);
  EXPECT_NEAR(q2.coefficient * std::pow(one.scale, q2.exponent), 0.01, 1e-12);
  EXPECT_FALSE(one.limited);
  EXPECT_NEAR(one.vertical_element_size, H / 12 * one.scale, 1e-12);
  EXPECT_NEAR(one.load_element_size, 0.0516 * H * one.scale, 1e-12);  // the measured family's
  // A looser request gives coarser elements, never past the measured range.
  const AccuracySizes loose = sizes_for_accuracy(0.5, q2, H);
  EXPECT_DOUBLE_EQ(loose.scale, q2.largest_scale);
  EXPECT_TRUE(loose.limited);  // outside the measured range, though met
  EXPECT_LT(loose.predicted_error, 0.5);
  EXPECT_GT(loose.element_size, one.element_size);
  // Below the model's floor the request cannot be met: limited, at the finest measured scale.
  const AccuracySizes tight = sizes_for_accuracy(0.001, q2, H);
  EXPECT_TRUE(tight.limited);
  EXPECT_DOUBLE_EQ(tight.scale, q2.smallest_scale);
  EXPECT_GE(tight.predicted_error, q2.floor);
}

}  // namespace
}  // namespace cvd::fem
