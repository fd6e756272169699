// `cvd dem` with dem.route = "minimiser" and "auto": a run directory whose
// states are in equilibrium by the DEM's own forces, the response carried by
// the walls, and the route, its methods and reasons recorded in the summary.
#include <gtest/gtest.h>

#include "tests/static/dem_cli.hpp"

using namespace cvd::static_tests;

namespace {

void run_route(const std::string& route, const std::string& expected_response_method) {
  const fs::path dir = scene_dir("route_" + route,
                                 "[box]\nn = 3\nlayers = 4\n[contact]\nmu = 1\n[load]\nforce = 2\n"
                                 "[dem]\nroute = \"" + route + "\"\nthreads = 1\n[output]\nvtk = false\n");
  const auto r = run_dem(dir, "run");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto summary = read_summary(dir / "run");
  EXPECT_EQ(summary["route"], route);
  EXPECT_FALSE(summary["route_reason"].get<std::string>().empty());
  ASSERT_EQ(summary["route_stages"].size(), 2u);
  EXPECT_EQ(summary["route_stages"][0]["method"],
            "minimiser (damped dynamics for the fall, 5000 steps, then FIRE)");
  EXPECT_EQ(summary["route_stages"][1]["method"], expected_response_method);
  for (const auto& st : summary["route_stages"]) {
    EXPECT_FALSE(st["fell_back_to_dynamics"].get<bool>());
    EXPECT_LT(st["static_max_force"].get<double>(), 1e-6);
    EXPECT_LT(st["hold_drift"].get<double>(), 1e-9);
    EXPECT_GT(st["hold_steps"].get<long>(), 0);
  }
  // The settle's counts add up to its steps in the stage summary: the
  // fall (100 t_c at t_c/50), the FIRE iterations (which advance a copy of
  // the engine, not its step count), the hold; the response has no fall.
  const auto& settle = summary["route_stages"][0];
  EXPECT_EQ(settle["fall_steps"].get<long>(), 5000);
  EXPECT_EQ(settle["fall_steps"].get<long>() + settle["hold_steps"].get<long>(),
            summary["settle"]["steps"].get<long>());
  EXPECT_GT(settle["iterations"].get<long>(), 0);
  EXPECT_EQ(summary["route_stages"][1]["fall_steps"].get<long>(), 0);
  EXPECT_EQ(summary["route_stages"][1]["hold_steps"].get<long>(), summary["relax"]["steps"].get<long>());
  EXPECT_LT(summary["max_residual_force"].get<double>(), 1e-6);

  // Each particle's net force is below dem.force_tol = 1e-6 mg in both states.
  const long particles = summary["particles"].get<long>();
  EXPECT_NEAR(wall_load(dir / "run"), 2.0, 2 * 1e-6 * static_cast<double>(particles));
  fs::remove_all(dir);
}

}  // namespace

TEST(StaticRouteCli, MinimiserRoute) { run_route("minimiser", "minimiser (Newton, active set)"); }
TEST(StaticRouteCli, AutoRoute) { run_route("auto", "minimiser (FIRE)"); }
