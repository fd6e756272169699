// ElasticBox::solve_with_stiffness (a fit's candidates on one mesh): a
// re-solve with another stiffness must equal a fresh ElasticBox of that
// stiffness to solver tolerance, with the AMG of the earlier matrix reused
// as the preconditioner or rebuilt, and the point evaluation kept between
// solves must follow the new solution.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "fem/elastic_box.hpp"
#include "fem/materials.hpp"

namespace cvd::fem {
namespace {

// A box above the direct solver's limit, solved by CG + AMG to a tight
// tolerance so that two solves of one system agree far below the checks.
ElasticProblem cg_box(const Voigt& stiffness) {
  ElasticProblem p;
  p.box = {6, 6, 4};
  p.stiffness = stiffness;
  p.faces[BoundaryId::base] = FaceCondition::sliding;
  for (const unsigned id : {BoundaryId::xlo, BoundaryId::xhi}) p.faces[id] = FaceCondition::sliding;
  for (const unsigned id : {BoundaryId::ylo, BoundaryId::yhi}) p.faces[id] = FaceCondition::bonded;
  p.faces[BoundaryId::top] = FaceCondition::free;
  p.load_force = 1;
  p.load_radius = 0.5;
  p.mesh.element_size = 0.4;
  p.mesh.load_element_size = 0.2;
  p.mesh.fine_zone_radius = 0.375;
  p.solver.kind = Solver::cg_amg;
  p.solver.tolerance = 1e-12;
  return p;
}

Voigt isotropic(double nu) { return cubic_voigt(isotropic_constants(1, nu)); }

std::vector<Vec3> probe_points() {
  std::vector<Vec3> pts;
  for (double x : {-2.9, -1.3, 0.0, 0.45, 2.2})
    for (double z : {0.1, 1.7, 3.5, 4.0}) pts.push_back({x, 0.3 * x, z});
  return pts;
}

// Largest difference of the displacements at the probes and of the base
// nodal reactions, each relative to the fresh solve's largest value.
struct Difference {
  double displacement = 0, reaction = 0;
};

Difference difference(const ElasticBox& a, const ElasticBox& b) {
  Difference d;
  const auto ua = a.displacement_at(probe_points()), ub = b.displacement_at(probe_points());
  double u_max = 0;
  for (std::size_t k = 0; k < ua.size(); ++k)
    for (int c = 0; c < 3; ++c) {
      u_max = std::max(u_max, std::abs(ub[k][c]));
      d.displacement = std::max(d.displacement, std::abs(ua[k][c] - ub[k][c]));
    }
  const auto ra = a.base_traction(), rb = b.base_traction();
  EXPECT_EQ(ra.size(), rb.size());
  double r_max = 0;
  for (std::size_t k = 0; k < std::min(ra.size(), rb.size()); ++k) {
    EXPECT_EQ(ra[k].x, rb[k].x);
    EXPECT_EQ(ra[k].y, rb[k].y);
    r_max = std::max(r_max, std::abs(rb[k].force_z));
    d.reaction = std::max(d.reaction, std::abs(ra[k].force_z - rb[k].force_z));
  }
  EXPECT_GT(u_max, 0);
  EXPECT_GT(r_max, 0);
  d.displacement /= u_max;
  d.reaction /= r_max;
  return d;
}

TEST(SolveWithStiffness, EqualsAFreshBoxOfTheSameMaterial) {
  ElasticBox reused(cg_box(isotropic(0.1)));
  reused.run();
  ASSERT_EQ(reused.report().solver, "cg-amg");
  ASSERT_GT(reused.report().cycles.back().dofs, 8000);
  const int fresh_iterations = reused.report().cycles.back().iterations;
  (void)reused.displacement_at(probe_points());  // locate the probes on the first solution

  // Isotropic nu = 0.1 -> 0.15: the old AMG serves.
  reused.solve_with_stiffness(isotropic(0.15));
  const CycleReport& near = reused.report().cycles.back();
  EXPECT_TRUE(near.preconditioner_reused);
  EXPECT_LE(near.iterations, 3 * fresh_iterations);
  std::cout << "fresh AMG: " << fresh_iterations << " iterations; reused at nu 0.1 -> 0.15: " << near.iterations
            << "\n";
  {
    ElasticBox fresh(cg_box(isotropic(0.15)));
    fresh.run();
    const Difference d = difference(reused, fresh);
    EXPECT_LT(d.displacement, 1e-8);
    EXPECT_LT(d.reaction, 1e-8);
    // The reactions balance the load as in a fresh solve.
    EXPECT_NEAR(reused.report().total_reaction[2], 1.0, 1e-9);
  }

  // A cubic solid (Zener ratio 2), the AMG rebuilt for it.
  const Voigt cubic = cubic_voigt({1, 0.5, 0.5});
  reused.solve_with_stiffness(cubic, 0.0);
  EXPECT_FALSE(reused.report().cycles.back().preconditioner_reused);
  {
    ElasticBox fresh(cg_box(cubic));
    fresh.run();
    const Difference d = difference(reused, fresh);
    EXPECT_LT(d.displacement, 1e-8);
    EXPECT_LT(d.reaction, 1e-8);
  }
}

TEST(SolveWithStiffness, NeedsARunFirst) {
  ElasticBox box(cg_box(isotropic(0.2)));
  EXPECT_THROW(box.solve_with_stiffness(isotropic(0.3)), SolverFailure);
}

}  // namespace
}  // namespace cvd::fem
