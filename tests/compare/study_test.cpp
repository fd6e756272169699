// `cvd study` on a tiny scene (72 particles, no FEM): the force sweep's
// runs, its linear regime and its page; bad study files exit 2 naming the
// file, line and key, with nothing written.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/support/test_support.hpp"

namespace {
namespace fs = std::filesystem;
using nlohmann::json;
constexpr auto& run = cvd::testing_support::run_command;

const char* tiny_scene =
    "name = \"tiny\"\n"
    "[box]\nn = 3\nlayers = 4\n"
    "[dem]\nsettle_ke_tol = 1e-10\nrelax_ke_tol = 1e-12\nforce_tol = 1e-4\nthreads = 2\n"
    "[cg]\nspacing = 0.25\n"
    "[fem]\nenabled = false\n";

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

class Study : public ::testing::Test {
 protected:
  void SetUp() override {
    work_ = fs::temp_directory_path() / ("cvd_study_test_" + std::to_string(getpid()) + "_" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(work_);
    fs::create_directories(work_);
    std::ofstream(work_ / "tiny.toml") << tiny_scene;
  }
  void TearDown() override { fs::remove_all(work_); }
  cvd::testing_support::CommandResult study(const std::string& text, const fs::path& out) {
    std::ofstream(work_ / "study.toml") << text;
    return run("cd " + work_.string() + " && timeout 600 " + std::string(CVD_BINARY) + " study study.toml -o " +
               out.string());
  }
  fs::path work_;
};

// On the linear route the response is the contact network's linear solve,
// so F_B/F_app is the same at every force (to the hold's rest tolerance),
// and the linear regime spans the whole sweep.
TEST_F(Study, LinearRouteSweepIsLinearAndItsRegimeSpansEveryForce) {
  const fs::path out = work_ / "out";
  const auto r = study("scene = \"tiny.toml\"\nforces = [2, 0.5, 1]\nroute = \"linear\"\n", out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find((out / "study.html").string()), std::string::npos);
  const json s = json::parse(slurp(out / "study.json"));
  ASSERT_EQ(s["runs"].size(), 3u);
  EXPECT_EQ(s["route"], "linear");
  double lo = 1e300, hi = 0;
  for (const json& run_entry : s["runs"]) {
    const fs::path dir = run_entry["dir"].get<std::string>();
    const fs::path run_dir = dir.is_absolute() ? dir : work_ / dir;
    // Each run is the scene at its own force, compared on its own.
    const json m = json::parse(slurp(run_dir / "compare" / "metrics.json"));
    EXPECT_DOUBLE_EQ(m["settings"]["force"].get<double>(), run_entry["force"].get<double>());
    EXPECT_DOUBLE_EQ(run_entry["dem"].get<double>(),
                     m["plane"]["sources"]["dem"]["fitted_force_over_applied"].get<double>());
    EXPECT_FALSE(fs::exists(run_dir / "report.html"));  // one page for the study
    lo = std::min(lo, run_entry["dem"].get<double>()), hi = std::max(hi, run_entry["dem"].get<double>());
  }
  EXPECT_GT(lo, 0.5);
  EXPECT_LT(hi / lo - 1, 1e-5);
  const json& lin = s["linear_regime"]["dem"];
  EXPECT_EQ(lin["runs"], 3);
  EXPECT_DOUBLE_EQ(lin["force_lo"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(lin["force_hi"].get<double>(), 2.0);
  const std::string page = slurp(out / "study.html");
  EXPECT_EQ(page.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(page.find("data:image/png;base64,"), std::string::npos);
  EXPECT_FALSE(fs::exists(out / ".study_report.py"));
}

// Damped dynamics at 50 mg on a 72-particle box (its weight is 72 mg) is
// far outside the linear response: the regime ends before it (measured
// F_B/F_app 0.945, 0.953 at 0.5 and 1 mg, 1.10 at 50 mg).
TEST_F(Study, DynamicsSweepEndsItsLinearRegimeBeforeALargeForce) {
  const fs::path out = work_ / "out";
  const auto r = study("scene = \"tiny.toml\"\nforces = [0.5, 1, 50]\n", out);
  ASSERT_EQ(r.status, 0) << r.output;
  const json s = json::parse(slurp(out / "study.json"));
  const json& lin = s["linear_regime"]["dem"];
  EXPECT_DOUBLE_EQ(lin["force_lo"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(lin["force_hi"].get<double>(), 1.0);
  EXPECT_GT(s["runs"][2]["dem"].get<double>() / lin["mean_ratio"].get<double>(), 1.05);
}

TEST_F(Study, BadStudyFilesExitTwoNamingLineAndKeyAndWriteNothing) {
  const fs::path out = work_ / "out";
  for (auto [text, expect] :
       {std::pair{"scene = \"tiny.toml\"\nforces = [1]\n", "study.toml:2: key 'forces'"},
        std::pair{"scene = \"tiny.toml\"\nforces = [1, -2]\n", "study.toml:2: key 'forces'"},
        std::pair{"scene = \"tiny.toml\"\nforces = [1, 2]\nforce = 3\n", "study.toml:3: key 'force'"},
        std::pair{"scene = \"none.toml\"\nforces = [1, 2]\n", "study.toml:1: key 'scene'"},
        std::pair{"forces = [1, 2]\n", "key 'scene'"},
        std::pair{"scene = \"tiny.toml\"\nforces = [1, 2]\nroute = \"fast\"\n", "study.toml:3: key 'route'"}}) {
    SCOPED_TRACE(text);
    const auto r = study(text, out);
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find(expect), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out));
  }
}

}  // namespace
