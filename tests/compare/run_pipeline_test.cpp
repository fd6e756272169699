// `cvd run` on a tiny scene: every file of the run directory (docs/design.md),
// reuse of results already there, refusal of a directory holding another
// scene. In a build without the `cvd dem` subcommand the DEM states are made
// here with the DEM library (dem::run_protocol) and `cvd run` runs every
// later stage on them (its reuse path); the DEM's own ParaView files are then
// not expected.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/scene.hpp"
#include "dem/engine.hpp"
#include "dem/packing.hpp"
#include "dem/protocol.hpp"
#include "dem/snapshot_io.hpp"
#include "compare/metrics.hpp"
#include "metrics_schema.hpp"
#include "tests/support/test_support.hpp"

namespace {
namespace fs = std::filesystem;

using cvd::testing_support::read_file;
using Result = cvd::testing_support::CommandResult;
constexpr auto& run = cvd::testing_support::run_command;

const std::string tiny_scene = std::string(cvd::testing_support::tiny_scene) +
                               "side_walls = true\n"
                               "[fem]\nelement_size = 1.0\nload_element_size = 0.5\n";

// The DEM stage through the library: settle, load, relax; both snapshots.
void make_dem_states(const fs::path& dir) {
  using namespace cvd;
  const app::Scene scene = app::parse_scene_string(tiny_scene, "tiny.toml");
  dem::Engine e(scene.dem, dem::fcc_packing(scene.dem), 1);
  const auto r = dem::run_protocol(e, scene.dem, dem::loaded_particles(scene.dem.box, scene.dem.load.particles), {});
  fs::create_directories(dir / "dem");
  dem::write_snapshot((dir / "dem" / "initial.snap").string(), r.initial);
  dem::write_snapshot((dir / "dem" / "final.snap").string(), r.final_state);
  std::ofstream(dir / "dem" / "summary.json") << "{\"steps\": " << r.settle.steps + r.relax.steps << "}\n";
}

TEST(RunPipeline, TinySceneProducesTheWholeRunDirectory) {
  const Result help = run(std::string(CVD_BINARY) + " --help");
  const bool has_dem = help.output.find("\n  dem ") != std::string::npos;
  const fs::path work = fs::temp_directory_path() / ("cvd_run_test_" + std::to_string(getpid()));
  fs::remove_all(work);
  fs::create_directories(work);
  std::ofstream(work / "tiny.toml") << tiny_scene;
  const fs::path dir = work / "run";
  if (!has_dem) make_dem_states(dir);
  const Result r = run("timeout 600 " + std::string(CVD_BINARY) + " run " + (work / "tiny.toml").string() + " -o " +
                       dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find((dir / "report.html").string()), std::string::npos) << r.output;
  if (has_dem) {
    EXPECT_TRUE(fs::exists(dir / "dem" / "particles.pvd"));
  }
  for (const char* f : {"scene.resolved.toml", "dem/initial.snap", "dem/final.snap", "dem/summary.json",
                        "cg/base.csv", "cg/base.vti", "cg/base_force.csv", "cg/slice_y0.csv",
                        "cg/side_xlo.csv", "fem/base.csv", "fem/slice_y0_displacement.csv", "fem/base_traction.csv",
                        "fem/summary.json", "fem/solution.pvtu", "fem_lattice/base.csv", "fem_lattice/summary.json",
                        "compare/metrics.json", "report.html"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  const nlohmann::json m = nlohmann::json::parse(std::ifstream(dir / "compare" / "metrics.json"));
  for (const char* stage : {"cg", "fem", "fem_lattice", "compare"})
    EXPECT_TRUE(m["timings_seconds"].contains(stage)) << stage;
  if (has_dem) {
    EXPECT_TRUE(m["timings_seconds"].contains("dem"));
  }
  EXPECT_TRUE(m["plane"]["sources"].contains("dem"));
  EXPECT_TRUE(m["displacement"].contains("dem"));
  // The FEM wall maps beside the DEM's are kernel-averaged too (cut at the wall and the base).
  EXPECT_TRUE(fs::exists(dir / "fem" / "smoothed_side_xlo.csv"));
  EXPECT_FALSE(fs::exists(dir / "fem" / "smoothed_slice_y0.csv"));  // a slice inside the box, not a wall
  EXPECT_TRUE(m["side_walls"]["side_xlo"]["fem"]["smoothed_3d"]["dem_misfit"].is_object()) << m["side_walls"].dump();
  // A whole pipeline's metrics: every key documented (docs/comparison.md's
  // table), and read back through the records key for key.
  {
    const auto doc =
        cvd::compare::testing::documented_metrics_keys(std::string(CVD_SOURCE_DIR) + "/docs/comparison.md");
    std::string list;
    for (const auto& k : cvd::compare::testing::undocumented_metrics_keys(m, doc)) list += k + "\n";
    EXPECT_TRUE(list.empty()) << "undocumented keys:\n" << list;
    const cvd::compare::MetricsFile typed = cvd::compare::read_metrics((dir / "compare" / "metrics.json").string());
    EXPECT_EQ(nlohmann::json::parse(nlohmann::json(typed).dump()), m);
  }

  // Run again: everything is reused (the snapshots are not rewritten).
  const auto stamp = fs::last_write_time(dir / "dem" / "final.snap");
  const Result again = run(std::string(CVD_BINARY) + " run " + (work / "tiny.toml").string() + " -o " + dir.string());
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_EQ(fs::last_write_time(dir / "dem" / "final.snap"), stamp);

  // With --fit: the solids fitted in the box (cvd fit), everything else reused.
  const Result fitted = run("timeout 600 " + std::string(CVD_BINARY) + " run --fit " + (work / "tiny.toml").string() +
                            " -o " + dir.string());
  ASSERT_EQ(fitted.status, 0) << fitted.output;
  EXPECT_EQ(fs::last_write_time(dir / "dem" / "final.snap"), stamp);
  const nlohmann::json f = nlohmann::json::parse(std::ifstream(dir / "fit" / "summary.json"));
  const nlohmann::json mf = nlohmann::json::parse(std::ifstream(dir / "compare" / "metrics.json"));
  EXPECT_EQ(mf["fitted_in_box"], f);
  const auto& iso = f["isotropic"];
  // The best is the least misfit of all the solves, inside its +10 % range, inside [0, 0.45].
  double least = 1e300;
  for (const auto& s : iso["misfit_by_nu"]) least = std::min(least, s[1].get<double>());
  EXPECT_EQ(iso["misfit"].get<double>(), least);
  EXPECT_LE(iso["within_10_percent"][0].get<double>(), iso["nu"].get<double>());
  EXPECT_GE(iso["within_10_percent"][1].get<double>(), iso["nu"].get<double>());
  EXPECT_GE(iso["nu"].get<double>(), 0.0);
  EXPECT_LE(iso["nu"].get<double>(), 0.45);
  EXPECT_GT(iso["E"].get<double>(), 0.0);
  const auto& cub = f["cubic"];
  EXPECT_GT(cub["C11"].get<double>(), cub["C12"].get<double>());  // positive definite
  EXPECT_GT(cub["C44"].get<double>(), 0.0);
  EXPECT_GT(cub["C11"].get<double>() + 2 * cub["C12"].get<double>(), 0.0);
  // Two ratios fit at least as well as one (the isotropic line lies in the cubic plane).
  EXPECT_LE(cub["misfit"].get<double>(), iso["misfit"].get<double>() * (1 + 1e-3));
  EXPECT_NE(read_file(dir / "report.html").find("Constants fitted in the box"), std::string::npos);
  // One box for all the solves, on the FEM stage's own mesh (gmsh, the scene's sizes): its cells and DOFs.
  const nlohmann::json fem_summary = nlohmann::json::parse(std::ifstream(dir / "fem" / "summary.json"));
  EXPECT_EQ(f["box"]["solves"].get<int>(),
            iso["solves"].get<int>() + cub["solves"].get<int>() + f["box"]["map_solves"].get<int>());
  EXPECT_EQ(f["box"]["cells"], fem_summary["cells"]);
  EXPECT_EQ(f["box"]["dofs"], fem_summary["dofs"]);
  EXPECT_TRUE(fs::exists(dir / "fit" / "box.msh"));
  // The locking check: each best solid once more in the mixed formulation, on the same mesh.
  for (const char* kind : {"isotropic", "cubic"}) {
    const auto& c = f[kind]["mixed_check"];
    EXPECT_EQ(c["solves"].get<int>(), 1) << kind;
    EXPECT_EQ(c["misfit_in_fit"], f[kind]["misfit"]) << kind;
    EXPECT_GE(c["misfit"].get<double>(), 0.0) << kind;
    EXPECT_EQ(c["discretisation_limited"].get<bool>(),
              std::abs(c["misfit"].get<double>() - c["misfit_in_fit"].get<double>()) >
                  c["misfit_allowance"].get<double>())
        << kind;
  }
  EXPECT_EQ(f["discretisation_check"]["elements"], "Q2-Q1");
  EXPECT_EQ(f["discretisation_check"]["cells"], fem_summary["cells"]);
  EXPECT_EQ(f["discretisation_check"]["solves"].get<int>(), 2);
  // The fitted solids' base maps on the DEM map's points, one column per solid.
  const std::string maps = read_file(dir / "fit" / "base_force_fitted.csv");
  EXPECT_EQ(maps.substr(0, maps.find('\n')), "x,y,isotropic,cubic,isotropic_mixed,cubic_mixed");
  const std::string dem_map = read_file(dir / "cg" / "base_force.csv");
  EXPECT_EQ(std::count(maps.begin(), maps.end(), '\n'), std::count(dem_map.begin(), dem_map.end(), '\n'));
  EXPECT_NE(read_file(dir / "report.html").find("Fitted solids' base force maps"), std::string::npos);

  // Another scene into the same directory is refused, naming the file.
  std::ofstream(work / "other.toml") << std::string(tiny_scene) + "[load]\nforce = 2\n";
  const Result other = run(std::string(CVD_BINARY) + " run " + (work / "other.toml").string() + " -o " + dir.string());
  EXPECT_EQ(other.status, 2) << other.output;
  EXPECT_NE(other.output.find("scene.resolved.toml"), std::string::npos) << other.output;
  fs::remove_all(work);
}

}  // namespace
