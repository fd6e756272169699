// Homogeneous exact solutions: an affine displacement u = G x (any G, so
// strain plus rotation) imposed on the base and the sides, with the matching
// constant traction sigma e_z on the top, is in the Q1 and Q2 spaces, so the
// FEM must reproduce the uniform stress C : sym(G) to round-off, on a graded
// mesh, for isotropic, cubic and lattice stiffness, on deal.II's and gmsh's
// meshes. Also: cubic with C11 = C12 + 2 C44 is the isotropic solver.
#include <gtest/gtest.h>

#include <cmath>

#include "fem/elastic_box.hpp"
#include "fem/gmsh_mesh.hpp"

namespace cvd::fem {
namespace {

const double G[3][3] = {{1.0e-3, 0.4e-3, -0.2e-3}, {-0.1e-3, -0.5e-3, 0.3e-3}, {0.25e-3, 0.6e-3, 0.8e-3}};

// Tension-positive sigma = C : sym(G).
std::array<std::array<double, 3>, 3> exact_stress(const Voigt& v) {
  const Tensor4 C = tensor_from_voigt(v);
  std::array<std::array<double, 3>, 3> s{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) s[i][j] += C[i][j][k][l] * 0.5 * (G[k][l] + G[l][k]);
  return s;
}

ElasticProblem homogeneous_problem(const Voigt& stiffness, int degree) {
  ElasticProblem p;
  p.box = {3.0, 2.2, 1.7};
  p.stiffness = stiffness;
  p.degree = degree;
  for (const unsigned id : support_boundaries) p.faces[id] = FaceCondition::prescribed;
  p.prescribed_displacement = [](const Vec3& x) {
    Vec3 u{};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) u[i] += G[i][j] * x[j];
    return u;
  };
  const auto s = exact_stress(stiffness);
  p.top_traction = [s](const Vec3&) { return Vec3{s[0][2], s[1][2], s[2][2]}; };
  p.mesh.source = MeshSource::dealii;
  p.mesh.element_size = 0.7;
  p.mesh.load_element_size = 0.2;
  p.mesh.fine_zone_radius = 0.3;
  // Direct for Q1; CG + AMG to 1e-13 for Q2, whose direct factorisation is slow.
  p.solver.kind = degree == 1 ? Solver::direct : Solver::cg_amg;
  p.solver.tolerance = 1e-13;
  return p;
}

// Points inside cells, on faces, on the base and at corners.
std::vector<Vec3> probe_points() {
  return {{0.1, 0.2, 0.3}, {0, 0, 0}, {1.5, 1.1, 1.7}, {-1.5, -1.1, 0}, {0.37, -0.81, 1.2},
          {-1.2, 0.9, 0.85}, {0.0, 0.0, 1.7}, {1.0, -0.3, 0.0}};
}

void expect_uniform_stress(const ElasticBox& box, const Voigt& stiffness) {
  const auto s = exact_stress(stiffness);
  // compression positive, order xx yy zz xy xz yz
  const double expect[6] = {-s[0][0], -s[1][1], -s[2][2], -s[0][1], -s[0][2], -s[1][2]};
  double scale = 0;
  for (double e : expect) scale = std::max(scale, std::abs(e));
  const auto pts = probe_points();
  const auto got = box.stress_at(pts);
  for (std::size_t k = 0; k < pts.size(); ++k)
    for (int c = 0; c < 6; ++c) EXPECT_NEAR(got[k][c], expect[c], 1e-9 * scale) << "point " << k << " comp " << c;
  const auto u = box.displacement_at(pts);
  for (std::size_t k = 0; k < pts.size(); ++k)
    for (int i = 0; i < 3; ++i) {
      double ex = 0;
      for (int j = 0; j < 3; ++j) ex += G[i][j] * pts[k][j];
      EXPECT_NEAR(u[k][i], ex, 1e-12);
    }
}

struct Case {
  const char* name;
  Voigt stiffness;
};

std::vector<Case> materials() {
  return {{"isotropic", cubic_voigt(isotropic_constants(1.0, 0.3))},
          {"cubic", cubic_voigt({3.0, 1.2, 0.4})},
          {"lattice", cubic_voigt(lattice_constants(1e5, 2e4, 1.0))}};
}

TEST(Homogeneous, Q1AndQ2ReproduceUniformStress) {
  for (const auto& m : materials())
    for (const int degree : {1, 2}) {
      SCOPED_TRACE(std::string(m.name) + " Q" + std::to_string(degree));
      ElasticBox box(homogeneous_problem(m.stiffness, degree));
      box.run();
      EXPECT_LT(box.report().cycles.back().residual, 1e-12);
      EXPECT_EQ(box.report().solver, degree == 1 ? "direct" : "cg-amg");
      expect_uniform_stress(box, m.stiffness);
    }
}

TEST(Homogeneous, IterativeSolverOnAGmshMesh) {
  const std::string msh = ::testing::TempDir() + "/homogeneous_box.msh";
  GmshBoxParameters g;
  g.lx = 3.0; g.ly = 2.2; g.height = 1.7;
  g.load_element_size = 0.2; g.element_size = 0.7; g.fine_zone = 0.3;
  run_gmsh_box(CVD_GMSH, std::string(CVD_SOURCE_DIR) + "/meshes/box.geo", g, msh);
  const Voigt v = cubic_voigt({3.0, 1.2, 0.4});
  ElasticProblem p = homogeneous_problem(v, 1);
  p.mesh.source = MeshSource::gmsh;
  p.mesh.msh_file = msh;
  p.solver.kind = Solver::cg_amg;
  p.solver.tolerance = 1e-13;
  ElasticBox box(p);
  box.run();
  EXPECT_GT(box.report().cycles.back().iterations, 0);
  expect_uniform_stress(box, v);
}

// Cubic constants on the isotropy line C11 = C12 + 2 C44 are an isotropic
// solid with lambda = C12, G = C44: E = G (3 lambda + 2 G) / (lambda + G),
// nu = lambda / (2 (lambda + G)). The scene's two routes must agree.
TEST(Homogeneous, CubicOnTheIsotropyLineIsTheIsotropicSolver) {
  FemConfig cubic;
  cubic.material = Material::cubic;
  cubic.c12 = 0.9; cubic.c44 = 0.55; cubic.c11 = cubic.c12 + 2 * cubic.c44;
  FemConfig iso;
  const double lambda = cubic.c12, mu = cubic.c44;
  iso.youngs_modulus = mu * (3 * lambda + 2 * mu) / (lambda + mu);
  iso.poisson_ratio = lambda / (2 * (lambda + mu));
  std::vector<std::string> warnings;
  std::vector<std::vector<Stress6>> results;
  for (const FemConfig& f : {cubic, iso}) {
    ElasticProblem p;
    p.box = {4.0, 4.0, 2.0};
    p.stiffness = stiffness_for(f, {}, warnings);
    p.faces[BoundaryId::xlo] = p.faces[BoundaryId::xhi] = FaceCondition::sliding;
    p.mesh.element_size = 0.5; p.mesh.load_element_size = 0.25;
    p.solver.kind = Solver::direct;
    ElasticBox box(p);
    box.run();
    results.push_back(box.stress_at({{0, 0, 0}, {0.7, -0.3, 0.5}, {1.2, 1.9, 1.0}}));
  }
  for (std::size_t k = 0; k < results[0].size(); ++k)
    for (int c = 0; c < 6; ++c) EXPECT_NEAR(results[0][k][c], results[1][k][c], 1e-12);
  EXPECT_GT(std::abs(results[0][0][2]), 1e-3);  // a real load response
}

}  // namespace
}  // namespace cvd::fem
