// `cvd demo`: the built-in scene is scenes/demo.toml (the same resolved
// scene; about 7 lattice constants square, frictional), and the demo runs
// end to end, in under 5 minutes, ending with the report's path,
// with the comparison's like-with-like maps and explanations in metrics.json.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "tests/support/test_support.hpp"

namespace {
namespace fs = std::filesystem;
constexpr auto& run = cvd::testing_support::run_command;

// `cvd check`'s output without its first line (which names the file).
std::string checked(const std::string& scene) {
  const auto r = run(std::string(CVD_BINARY) + " check " + scene);
  EXPECT_EQ(r.status, 0) << r.output;
  return r.output.substr(r.output.find('\n') + 1);
}

TEST(Demo, BuiltInSceneIsScenesDemoToml) {
  const fs::path work = fs::temp_directory_path() / ("cvd_demo_scene_" + std::to_string(getpid()));
  fs::create_directories(work);
  const auto printed = run(std::string(CVD_BINARY) + " demo --print-scene > " + (work / "demo.toml").string());
  ASSERT_EQ(printed.status, 0) << printed.output;
  const std::string builtin = checked((work / "demo.toml").string());
  EXPECT_EQ(builtin, checked(std::string(CVD_SOURCE_DIR) + "/scenes/demo.toml"));
  // What the demo promises: about 7 lattice constants square, frictional.
  EXPECT_NE(builtin.find("1372  (7 x 7 lattice constants, 14 layers"), std::string::npos) << builtin;
  EXPECT_NE(builtin.find("10.1924 d x 10.1924 d"), std::string::npos) << builtin;
  EXPECT_NE(builtin.find("[contact]"), std::string::npos);
  EXPECT_NE(builtin.find("mu = 1.0"), std::string::npos) << builtin;
  fs::remove_all(work);
}

TEST(Demo, RunsEndToEndAndEndsWithTheReportPath) {
  const fs::path work = fs::temp_directory_path() / ("cvd_demo_run_" + std::to_string(getpid()));
  fs::remove_all(work);
  const fs::path dir = work / "demo";
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = run("timeout 300 " + std::string(CVD_BINARY) + " demo -o " + dir.string() + " 2>/dev/null");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_LT(seconds, 300.0);
  std::string last = r.output;
  while (!last.empty() && last.back() == '\n') last.pop_back();
  last = last.substr(last.rfind('\n') + 1);
  EXPECT_EQ(last, (dir / "report.html").string());
  EXPECT_TRUE(fs::exists(dir / "report.html"));
  const nlohmann::json m = nlohmann::json::parse(std::ifstream(dir / "compare" / "metrics.json"));
  const auto& fem = m["plane"]["sources"]["fem"];
  // The FEM map beside the DEM is the 3-D kernel average the FEM stage wrote.
  EXPECT_TRUE(fs::exists(dir / "fem" / "smoothed_base.csv"));
  EXPECT_TRUE(fem.contains("smoothed_3d")) << fem.dump();
  EXPECT_TRUE(fem["smoothed_3d"]["dem_misfit"].is_object());
  // A width ratio is either a number or explained, with the 3/4-maximum width instead.
  const auto& dem = m["plane"]["sources"]["dem"];
  // The layer beside the DEM map is the kernel-averaged one; the point field keeps its own name.
  EXPECT_TRUE(dem["misfit"]["layer_cg"].is_object()) << dem.dump();
  EXPECT_TRUE(dem["misfit"]["layer_point"].is_object()) << dem.dump();
  EXPECT_TRUE(fs::exists(dir / "compare" / "profile_base_layer_cg.csv"));
  if (dem["width_ratio"].is_null()) {
    EXPECT_TRUE(dem["width_ratio_null_because"].is_string());
    EXPECT_TRUE(dem["width_at_fraction"]["width_ratio"].is_number()) << dem.dump();
  }
  // A fitted nu outside [0, 0.5) makes no fem_fitted run, and metrics say why.
  if (m.contains("fem_fitted")) {
    const double nu = m["fem_fitted"]["fitted_nu"].get<double>();
    EXPECT_EQ(m["fem_fitted"]["run"].get<bool>(), nu >= 0 && nu < 0.5);
    EXPECT_EQ(m["fem_fitted"].contains("skipped_because"), !(nu >= 0 && nu < 0.5));
  }
  std::cout << "cvd demo: " << seconds << " s wall\n";
  fs::remove_all(work);
}

}  // namespace
