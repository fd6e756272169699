// `cvd dem --keep-settled` and `--settled-from`: a run from another run's
// settled state is that run's continuation (bit for bit with the same scene),
// every route starts from the very same recorded state, and a scene that
// would have settled differently is refused with the key that differs.
#include <gtest/gtest.h>

#include <utility>

#include "dem/checkpoint.hpp"
#include "tests/static/dem_cli.hpp"

using namespace cvd::static_tests;

namespace {

std::string scene(double mu, double force, const std::string& route) {
  return "[box]\nn = 3\nlayers = 4\n[contact]\nmu = " + std::to_string(mu) + "\n[load]\nforce = " +
         std::to_string(force) + "\n[dem]\nroute = \"" + route + "\"\nthreads = 1\n[output]\nvtk = false\n";
}

class SettledFrom : public ::testing::Test {
 protected:
  // One settled source run for every test: dynamics, 0.05 mg, mu = 1.
  static void SetUpTestSuite() {
    source_dir = new fs::path(scene_dir("settled_source", scene(1, 0.05, "dynamics")));
    const auto r = run_dem(*source_dir, "run", "--keep-settled");
    ASSERT_EQ(r.status, 0) << r.output;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*source_dir);
    delete source_dir;
  }
  static fs::path source() { return *source_dir / "run"; }
  static fs::path* source_dir;
};
fs::path* SettledFrom::source_dir = nullptr;

}  // namespace

TEST_F(SettledFrom, DynamicsFromTheSettledStateIsTheSameRun) {
  ASSERT_TRUE(fs::exists(source() / "dem" / "settled.bin"));
  const fs::path dir = scene_dir("settled_same", scene(1, 0.05, "dynamics"));
  const auto r = run_dem(dir, "run", "--settled-from '" + source().string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : {"initial.snap", "final.snap"})
    EXPECT_EQ(snapshot_state(dir / "run" / "dem" / f), snapshot_state(source() / "dem" / f)) << f;
  const auto a = read_summary(source()), b = read_summary(dir / "run");
  EXPECT_EQ(b["settled_from"], fs::absolute(source()).lexically_normal().string());
  EXPECT_EQ(b["settle"]["steps"], a["settle"]["steps"]);
  EXPECT_EQ(b["settle_time_s"].get<double>(), 0.0);
  EXPECT_GT(a["settle_time_s"].get<double>(), 0.0);
  EXPECT_NEAR(a["settle_time_s"].get<double>() + a["response_time_s"].get<double>(),
              a["wall_time_s"].get<double>(), 1e-9);
  fs::remove_all(dir);
}

TEST_F(SettledFrom, EveryRouteStartsFromTheSameState) {
  for (const char* route : {"linear", "auto"}) {
    const fs::path dir = scene_dir(std::string("settled_") + route, scene(1, 0.1, route));
    const auto r = run_dem(dir, "run", "--settled-from '" + source().string() + "'");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_EQ(snapshot_state(dir / "run" / "dem" / "initial.snap"), snapshot_state(source() / "dem" / "initial.snap"))
        << route;
    const auto s = read_summary(dir / "run");
    EXPECT_EQ(s["route"], route);
    // The auto route's own tolerance leaves 1e-6 mg per particle.
    EXPECT_NEAR(wall_load(dir / "run"), 0.1, 2e-6 * s["particles"].get<double>()) << route;
    fs::remove_all(dir);
  }
}

TEST_F(SettledFrom, RefusesAStateThatAnotherSceneSettled) {
  const fs::path dir = scene_dir("settled_other", scene(0.5, 0.05, "dynamics"));
  const auto r = run_dem(dir, "run", "--settled-from '" + source().string() + "'");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("settled with another scene"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("mu = 0.5"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "run" / "dem" / "final.snap"));
  // A run directory without the settled state says how to make one.
  const auto missing = run_dem(dir, "run2", "--settled-from '" + dir.string() + "'");
  EXPECT_EQ(missing.status, 2) << missing.output;
  EXPECT_NE(missing.output.find("--keep-settled"), std::string::npos) << missing.output;
  fs::remove_all(dir);
}

TEST_F(SettledFrom, RefusesAStateThatNumbersItsParticlesOtherwise) {
  // The source's settled state with two particles' places swapped, as a state
  // saved by a build that numbers the lattice in another order would look:
  // the load would land on the wrong particles, so it is refused.
  const fs::path other = fs::path(::testing::TempDir()) / "settled_renumbered";
  fs::create_directories(other / "dem");
  auto ck = cvd::dem::read_checkpoint((source() / "dem" / "settled.bin").string());
  auto& p = ck.particles;
  const std::size_t last = p.size() - 1;
  std::swap(p.x[0], p.x[last]);
  std::swap(p.y[0], p.y[last]);
  std::swap(p.z[0], p.z[last]);
  cvd::dem::write_checkpoint((other / "dem" / "settled.bin").string(), ck);
  const fs::path dir = scene_dir("settled_renumbered_run", scene(1, 0.05, "dynamics"));
  const auto r = run_dem(dir, "run", "--settled-from '" + other.string() + "'");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("particle 0 lies"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("settled.bin"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "run" / "dem" / "final.snap"));
  // The unswapped state passes the same check (the test above runs from it).
  fs::remove_all(dir);
  fs::remove_all(other);
}
