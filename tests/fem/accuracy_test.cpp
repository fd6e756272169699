// The error model of fem/accuracy.hpp: the sizes it chooses meet
// the requested base-peak accuracy against the analytic bonded layer under
// the same disc load (compare/layer.hpp's transfer function K(s), Hankel
// integral by Simpson's rule here), on a box half the size of the one the
// model was measured on (20 d side, 7 layers, walls at 2.1 H), for Q2 and Q1;
// and the model's arithmetic (the scale for a request, the clamps).
#include <gtest/gtest.h>

#include <cmath>

#include "app/fem_box_scene.hpp"
#include "compare/layer.hpp"
#include "fem/accuracy.hpp"
#include "fem/box_problem.hpp"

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
};

AccuracyRun solve_with_accuracy(int degree, double accuracy) {
  dem::DemConfig d;
  d.box = {14, 14, 7};
  for (auto& w : d.wall) w.mu = 1;  // bonded base and sides
  FemConfig f;
  f.degree = degree;
  f.formulation = Formulation::displacement;
  f.mesh = MeshSource::dealii;
  const BoxScene scene = app::fem_box_scene(d);
  const AccuracySizes a =
      sizes_for_accuracy(accuracy, base_peak_error_model(degree == 2), scene.box.height, f.load_radius);
  f.element_size = a.element_size;
  f.load_element_size = a.load_element_size;
  f.vertical_element_size = a.vertical_element_size;
  std::vector<std::string> warnings;
  ElasticProblem p = box_problem(scene, f, "", warnings);
  ElasticBox box(p);
  box.run();
  const double fem = box.stress_at({{0, 0, 0}})[0][2];
  const double layer = bonded_layer_axis_szz(scene.box.height, f.poisson_ratio, f.load_radius, scene.load_force);
  return {fem / layer - 1, a.predicted_error, box.report().cycles.back().dofs};
}

TEST(FemAccuracy, Q2MeetsTheRequestAgainstTheBondedLayer) {
  const AccuracyRun r = solve_with_accuracy(2, 0.02);
  std::printf("Q2, accuracy 0.02: %ld DOFs, base peak %+.4f against the layer (model %.4f)\n", r.dofs, r.error,
              r.predicted);
  EXPECT_LE(std::abs(r.error), 0.02);
  EXPECT_NEAR(r.predicted, 0.02, 1e-12);
}

TEST(FemAccuracy, Q1MeetsTheRequestAgainstTheBondedLayer) {
  const AccuracyRun r = solve_with_accuracy(1, 0.09);
  std::printf("Q1, accuracy 0.09: %ld DOFs, base peak %+.4f against the layer (model %.4f)\n", r.dofs, r.error,
              r.predicted);
  EXPECT_LE(std::abs(r.error), 0.09);
}

TEST(FemAccuracy, ModelArithmetic) {
  const ErrorModel q2 = base_peak_error_model(true);
  const double H = 9.69, a = 0.5;
  // The scale solves C s^p = accuracy inside the measured range.
  const AccuracySizes one = sizes_for_accuracy(0.01, q2, H, a);
  EXPECT_NEAR(q2.coefficient * std::pow(one.scale, q2.exponent), 0.01, 1e-12);
  EXPECT_FALSE(one.limited);
  EXPECT_NEAR(one.vertical_element_size, H / 12 * one.scale, 1e-12);
  EXPECT_LE(one.load_element_size, a);  // the disc stays resolved
  // A looser request gives coarser elements, never past the measured range.
  const AccuracySizes loose = sizes_for_accuracy(0.5, q2, H, a);
  EXPECT_DOUBLE_EQ(loose.scale, q2.largest_scale);
  EXPECT_GT(loose.element_size, one.element_size);
  // Below the model's floor the request cannot be met: limited, at the finest measured scale.
  const AccuracySizes tight = sizes_for_accuracy(0.001, q2, H, a);
  EXPECT_TRUE(tight.limited);
  EXPECT_DOUBLE_EQ(tight.scale, q2.smallest_scale);
  EXPECT_GE(tight.predicted_error, q2.floor);
}

}  // namespace
}  // namespace cvd::fem
