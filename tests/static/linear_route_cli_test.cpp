// `cvd dem` with dem.route = "linear": the run directory of a dynamics run,
// with the response from one linear solve, force balance on the walls, and
// the route recorded in the summary.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

#include "dem/snapshot_io.hpp"

namespace fs = std::filesystem;
using namespace cvd::dem;

TEST(LinearRouteCli, WritesARunDirectoryWithBalancedResponse) {
  const fs::path dir = fs::temp_directory_path() / "cvd_linear_route";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path scene = dir / "scene.toml";
  std::ofstream(scene) << "[box]\nn = 3\nlayers = 4\n[contact]\nmu = 1\n[load]\nforce = 0.05\n"
                          "[dem]\nroute = \"linear\"\nthreads = 1\n[output]\nvtk = false\n";
  const std::string cmd = "'" CVD_BINARY "' dem '" + scene.string() + "' -o '" + (dir / "run").string() +
                          "' > '" + (dir / "log").string() + "' 2>&1";
  const int raw = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(raw) && WEXITSTATUS(raw) == 0) << std::ifstream(dir / "log").rdbuf();

  nlohmann::json summary;
  std::ifstream(dir / "run/dem/summary.json") >> summary;
  EXPECT_EQ(summary["route"], "linear");
  EXPECT_LT(summary["linear_response"]["relative_residual"].get<double>(), 1e-10);

  const Snapshot a = read_snapshot((dir / "run/dem/initial.snap").string());
  const Snapshot b = read_snapshot((dir / "run/dem/final.snap").string());
  double dz = 0;  // extra upward force of the walls on the packing
  for (const auto& w : b.wall_contacts) dz += w.force[2];
  for (const auto& w : a.wall_contacts) dz -= w.force[2];
  EXPECT_NEAR(dz, 0.05, 1e-9 * 0.05);
  fs::remove_all(dir);
}
