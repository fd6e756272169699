// `cvd dem` with dem.route = "minimiser" and "auto": a run directory whose
// states are in equilibrium by the DEM's own forces, the response carried by
// the walls, and the route, its methods and reasons recorded in the summary.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

#include "dem/snapshot_io.hpp"

namespace fs = std::filesystem;
using namespace cvd::dem;

namespace {

void run_route(const std::string& route, const std::string& expected_response_method) {
  const fs::path dir = fs::temp_directory_path() / ("cvd_static_route_" + route);
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path scene = dir / "scene.toml";
  std::ofstream(scene) << "[box]\nn = 3\nlayers = 4\n[contact]\nmu = 1\n[load]\nforce = 2\n"
                          "[dem]\nroute = \"" << route << "\"\nthreads = 1\n[output]\nvtk = false\n";
  const std::string cmd = "'" CVD_BINARY "' dem '" + scene.string() + "' -o '" + (dir / "run").string() +
                          "' > '" + (dir / "log").string() + "' 2>&1";
  const int raw = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(raw) && WEXITSTATUS(raw) == 0) << std::ifstream(dir / "log").rdbuf();

  nlohmann::json summary;
  std::ifstream(dir / "run/dem/summary.json") >> summary;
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
  EXPECT_LT(summary["max_residual_force"].get<double>(), 1e-6);

  const Snapshot a = read_snapshot((dir / "run/dem/initial.snap").string());
  const Snapshot b = read_snapshot((dir / "run/dem/final.snap").string());
  double dz = 0;  // extra upward force of the walls on the packing
  for (const auto& w : b.wall_contacts) dz += w.force[2];
  for (const auto& w : a.wall_contacts) dz -= w.force[2];
  // Each particle's net force is below dem.force_tol = 1e-6 mg in both states.
  EXPECT_NEAR(dz, 2.0, 2 * 1e-6 * static_cast<double>(b.size()));
  fs::remove_all(dir);
}

}  // namespace

TEST(StaticRouteCli, MinimiserRoute) { run_route("minimiser", "minimiser (Newton, active set)"); }
TEST(StaticRouteCli, AutoRoute) { run_route("auto", "minimiser (FIRE)"); }
