// The unknowns of the box mesh counted from the grading rule
// (fem/mesh_count.hpp), as `cvd study --dry-run`'s estimate takes them
// (app/study_cost.hpp), against deal.II's own counts of the same meshes as
// bench/fem/RESULTS.md records them ("Error model" and the formulation
// table: element_size 8 s, load_element_size 0.5 s, vertical H/12 s); and
// the closed-form step count against the steps themselves.
#include <gtest/gtest.h>

#include <string>

#include "app/scene.hpp"
#include "app/study_cost.hpp"
#include "fem/grading.hpp"

namespace cvd::fem {
namespace {

double estimated_unknowns(int n, double s, const std::string& fem_keys) {
  const app::Scene scene = app::parse_scene_string(
      "[box]\nn = " + std::to_string(n) + "\n[fem]\nelement_size = " + std::to_string(8 * s) +
          "\nload_element_size = " + std::to_string(0.5 * s) +
          "\nvertical_element_size = " + std::to_string(0.8077 * s) + "\n" + fem_keys,
      "count.toml");
  return app::fem_unknowns(scene);
}

TEST(MeshCount, UnknownsAreDealIIsOnTheMeasuredMeshes) {
  // 40 d box (n = 28), displacement formulation.
  EXPECT_EQ(estimated_unknowns(28, 1, "degree = 1\n"), 22218);
  EXPECT_EQ(estimated_unknowns(28, 0.5, "degree = 1\n"), 65598);
  EXPECT_EQ(estimated_unknowns(28, 0.25, "degree = 1\n"), 309825);
  EXPECT_EQ(estimated_unknowns(28, 1, "degree = 2\n"), 164025);
  EXPECT_EQ(estimated_unknowns(28, 2, "degree = 2\n"), 37845);
  EXPECT_EQ(estimated_unknowns(28, 3, "degree = 2\n"), 20625);
  EXPECT_EQ(estimated_unknowns(28, 4, "degree = 2\n"), 11907);
  // Mixed Q2-Q1 (here by "auto" at nu = 0.4, whatever fem.degree says) on the 40 d and 100 d boxes.
  EXPECT_EQ(estimated_unknowns(28, 1, "nu = 0.4\n"), 171431);
  EXPECT_EQ(estimated_unknowns(70, 1, "formulation = \"mixed\"\n"), 314855);
  EXPECT_EQ(estimated_unknowns(70, 1, "degree = 2\n"), 301401);
}

TEST(MeshCount, ClosedFormStepCountIsTheStepsCount) {
  for (const double length : {0.3, 2.37, 9.69239, 19.945, 49.64, 1234.5})
    for (const double h0 : {0.125, 0.25, 0.5, 0.7})
      for (const double h1 : {0.6, 1.0, 3.0, 8.0, 26.8})
        for (const double w : {0.75, 1.05}) {
          SCOPED_TRACE(std::to_string(length) + " " + std::to_string(h0) + " " + std::to_string(h1));
          EXPECT_EQ(graded_half_step_count(length, h0, h1, w),
                    static_cast<double>(graded_half_steps(length, h0, h1, w).size()));
        }
}

}  // namespace
}  // namespace cvd::fem
