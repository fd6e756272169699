// Half-space check: a box cut from the Boussinesq half-space, c below the
// surface point where F acts; the exact displacement is imposed on the base
// and the sides and the exact traction sigma e_z on the top. The base sigma_zz
// must converge to the analytic value at the rate of the element: the stress
// error of Q_p is O(h^p) (here measured as the RMS over base points that are
// not mesh nodes, relative to the peak).
#include <gtest/gtest.h>

#include <cmath>

#include "boussinesq.hpp"

namespace cvd::fem {
namespace {

using testing::Boussinesq;

const Boussinesq exact{1.0, 1.0, 0.25, 2.0 + 1.0};  // box height 2, load 1 above its top

TEST(Boussinesq, StressFromTheDisplacementMatchesTheClosedForms) {
  for (const Vec3 p : {Vec3{0.3, -0.4, 1.0}, Vec3{1.5, 0.7, 0.0}, Vec3{-0.2, 1.9, 1.8}}) {
    const auto s = exact.stress(p);
    EXPECT_NEAR(-s[2][2], exact.sigma_zz(p), 1e-9 * exact.sigma_zz(p));
    EXPECT_NEAR(-s[0][0], exact.sigma_xx(p), 1e-9 * exact.sigma_zz(p));
    // the surface above is traction free: sigma_zz -> 0 off the axis at zeta -> 0
  }
  const auto s = exact.stress({1.0, 0.5, exact.load_z - 1e-6});
  EXPECT_NEAR(s[2][2], 0.0, 1e-6);
}

double base_error(int degree, double h) {
  ElasticProblem p;
  p.box = {4.0, 4.0, 2.0};
  p.stiffness = cubic_voigt(isotropic_constants(exact.E, exact.nu));
  p.degree = degree;
  for (const unsigned id : support_boundaries) p.faces[id] = FaceCondition::prescribed;
  p.prescribed_displacement = [](const Vec3& x) { return exact.displacement(x); };
  p.top_traction = [](const Vec3& x) {
    const auto s = exact.stress(x);
    return Vec3{s[0][2], s[1][2], s[2][2]};
  };
  p.mesh.source = MeshSource::dealii;
  p.mesh.element_size = p.mesh.load_element_size = h;
  p.solver.kind = Solver::cg_amg;
  p.solver.tolerance = 1e-12;
  ElasticBox box(p);
  box.run();
  std::vector<Vec3> points;
  const int n = 17;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      points.push_back({-1.9 + 3.8 * i / (n - 1), -1.83 + 3.66 * j / (n - 1), 0.0});
  const auto s = box.stress_at(points);
  double sum = 0, peak = exact.sigma_zz({0, 0, 0});
  for (std::size_t k = 0; k < points.size(); ++k) {
    const double e = s[k][2] - exact.sigma_zz(points[k]);
    sum += e * e;
  }
  return std::sqrt(sum / points.size()) / peak;
}

void expect_rate(int degree, const std::vector<double>& h, double finest_error_below) {
  std::vector<double> e;
  for (double hk : h) e.push_back(base_error(degree, hk));
  for (std::size_t k = 0; k < e.size(); ++k) std::printf("Q%d h=%.4g error %.4e\n", degree, h[k], e[k]);
  const double rate = std::log(e[e.size() - 2] / e.back()) / std::log(h[h.size() - 2] / h.back());
  std::printf("Q%d observed rate %.3f (expected %d)\n", degree, rate, degree);
  EXPECT_NEAR(rate, degree, 0.3);
  EXPECT_LT(e.back(), finest_error_below);
  for (std::size_t k = 1; k < e.size(); ++k) EXPECT_LT(e[k], e[k - 1]);
}

TEST(Boussinesq, BaseStressConvergesAtFirstOrderForQ1) { expect_rate(1, {0.5, 0.25, 0.125}, 0.05); }

TEST(Boussinesq, BaseStressConvergesAtSecondOrderForQ2) { expect_rate(2, {1.0, 0.5, 0.25}, 0.01); }

}  // namespace
}  // namespace cvd::fem
