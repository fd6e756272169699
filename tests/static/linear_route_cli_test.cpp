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

TEST(LinearRouteCli, FallsBackToDynamicsBeyondItsRegime) {
  // 20 mg on the 3 x 3 x 4 box opens and slides so many contacts that the
  // linear network turns singular: the route says so and damped dynamics
  // from the same settled state gives the response, the dynamics route's
  // own bit for bit.
  const auto box = [](const std::string& route) {
    return "[box]\nn = 3\nlayers = 4\n[contact]\nmu = 1\n[load]\nforce = 20\n[dem]\nroute = \"" + route +
           "\"\nthreads = 1\n[output]\nvtk = false\n";
  };
  const fs::path dir = scene_dir("linear_fallback", box("linear"));
  std::ofstream(dir / "dynamics.toml") << box("dynamics");
  const auto r = run_dem(dir, "run");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("falling back to damped dynamics"), std::string::npos) << r.output;
  const auto summary = read_summary(dir / "run");
  EXPECT_EQ(summary["route"], "linear");
  EXPECT_NE(summary["route_reason"].get<std::string>().find("fell back to damped dynamics"), std::string::npos);
  ASSERT_EQ(summary["route_stages"].size(), 1u);
  EXPECT_TRUE(summary["route_stages"][0]["fell_back_to_dynamics"].get<bool>());
  const auto d = cvd::testing_support::run_command("'" CVD_BINARY "' dem '" + (dir / "dynamics.toml").string() +
                                                  "' -o '" + (dir / "dyn").string() + "'");
  ASSERT_EQ(d.status, 0) << d.output;
  EXPECT_EQ(snapshot_state(dir / "run" / "dem" / "final.snap"), snapshot_state(dir / "dyn" / "dem" / "final.snap"));
  fs::remove_all(dir);
}
