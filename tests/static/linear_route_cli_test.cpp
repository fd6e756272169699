// `cvd dem` with dem.route = "linear": the run directory of a dynamics run,
// with the response from the linear solves, force balance on the walls, and
// the route recorded in the summary.
#include <gtest/gtest.h>

#include "tests/static/dem_cli.hpp"

using namespace cvd::static_tests;

TEST(LinearRouteCli, WritesARunDirectoryWithBalancedResponse) {
  const fs::path dir = scene_dir("linear_route",
                                 "[box]\nn = 3\nlayers = 4\n[contact]\nmu = 1\n[load]\nforce = 0.05\n"
                                 "[dem]\nroute = \"linear\"\nthreads = 1\n[output]\nvtk = false\n");
  const auto r = run_dem(dir, "run");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto summary = read_summary(dir / "run");
  EXPECT_EQ(summary["route"], "linear");
  EXPECT_LT(summary["linear_response"]["relative_residual"].get<double>(), 1e-10);
  EXPECT_TRUE(summary["linear_response"]["active_set"]["converged"].get<bool>());
  EXPECT_NEAR(wall_load(dir / "run"), 0.05, 1e-9 * 0.05);
  fs::remove_all(dir);
}
