// The run-directory contract of `cvd cg` (docs/run_directory.md): the
// snapshots must belong to the scene it is given (by content hash, not
// path), its results replace DIR/cg whole or not at all, one writer at a
// time, and a write that fails names the file and its cause.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <nlohmann/json.hpp>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>

#include "app/scene.hpp"
#include "dem/snapshot_io.hpp"
#include "tests/support/test_support.hpp"

namespace cvd::cg {
namespace {

namespace fs = std::filesystem;
using testing_support::run_command;

// 3 x 3 lattice constants, 4 layers: 72 particles; the other scene 4 x 4, 5 layers: 160.
const char* small_scene = "[box]\nn = 3\nlayers = 4\n[load]\nparticles = 1\n[dem]\nsettle_ke_tol = 1e-6\n"
                          "relax_ke_tol = 1e-6\nforce_tol = 1e-2\n[cg]\nspacing = 0.2\n[output]\nvtk = false\n";
const char* other_scene = "[box]\nn = 4\nlayers = 5\n[load]\nparticles = 1\n[cg]\nspacing = 0.2\n"
                          "[output]\nvtk = false\n";

using testing_support::directory_contents;
using testing_support::read_file;
using testing_support::write_file;

std::string recorded_hash(const fs::path& summary) {
  return nlohmann::json::parse(read_file(summary)).at("scene_hash").get<std::string>();
}

// One 72-particle DEM run, shared by the tests (each copies it).
class CgStage : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("cvd_cg_stage_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    const auto r = run_command(std::string(CVD_BINARY) + " dem " + write_file(root_ / "a.toml", small_scene) + " -o " +
                               (root_ / "dem_run").string());
    ASSERT_EQ(r.status, 0) << r.output;
  }
  static void TearDownTestSuite() {
    if (!std::getenv("CVD_KEEP_TEST_DIRS")) fs::remove_all(root_);
  }
  void SetUp() override {
    run = root_ / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(run);
    fs::copy(root_ / "dem_run", run, fs::copy_options::recursive);
  }
  testing_support::CommandResult cg(const std::string& args, const std::string& prefix = "") const {
    return run_command(prefix + std::string(CVD_BINARY) + " cg " + run.string() + " " + args);
  }
  static fs::path root_;
  fs::path run;
};
fs::path CgStage::root_;

TEST_F(CgStage, SnapshotsOfAnotherSceneAreRefusedAndTheSameSceneByAnotherPathIsNot) {
  const auto refused = cg("--scene " + write_file(root_ / "big.toml", other_scene));
  EXPECT_EQ(refused.status, 2) << refused.output;
  const std::string own = (run / "scene.resolved.toml").string();
  EXPECT_NE(refused.output.find((run / "dem" / "initial.snap").string() + ": made for another scene, the one in " +
                                own),
            std::string::npos)
      << refused.output;
  EXPECT_FALSE(fs::exists(run / "cg"));
  EXPECT_FALSE(fs::exists(run / ".cg.partial"));

  // The same scene text at another path (its comment line names that path) is the same scene.
  const auto accepted = cg("--scene " + write_file(root_ / "elsewhere" / "copy.toml", small_scene));
  ASSERT_EQ(accepted.status, 0) << accepted.output;
  // Every stage file records one hash: the snapshot's header, dem/ and cg/ summaries.
  const std::string h = recorded_hash(run / "cg" / "summary.json");
  EXPECT_EQ(h, recorded_hash(run / "dem" / "summary.json"));
  EXPECT_EQ(h, app::scene_hash_text(dem::read_snapshot((run / "dem" / "final.snap").string()).scene_hash));
  EXPECT_NE(h, app::scene_hash_text(app::scene_hash(app::parse_scene_string(other_scene, "x.toml"))));
  EXPECT_FALSE(fs::exists(run / ".cg.partial"));
}

TEST_F(CgStage, ARefusedStageLeavesThePreviousResultsWhole) {
  ASSERT_EQ(cg("").status, 0);
  const auto before = directory_contents(run / "cg");
  EXPECT_EQ(cg("--scene " + write_file(root_ / "big.toml", other_scene)).status, 2);
  EXPECT_EQ(directory_contents(run / "cg"), before);
}

// A file-size limit (SIGXFSZ ignored, so writes fail with EFBIG) stands in
// for a full disk: the message names the file and the cause, the stage
// exits 1, and DIR/cg is the previous run's, whole; nothing temporary stays.
TEST_F(CgStage, AWriteThatFailsNamesTheFileAndLeavesThePreviousResultsWhole) {
  ASSERT_EQ(cg("").status, 0);
  const auto before = directory_contents(run / "cg");
  const auto failed = cg("", "trap '' XFSZ; ulimit -f 16; ");
  EXPECT_EQ(failed.status, 1) << failed.output;
  EXPECT_NE(failed.output.find((run / ".cg.partial").string()), std::string::npos) << failed.output;
  EXPECT_NE(failed.output.find(".csv.tmp: cannot write: the file would exceed the size limit (EFBIG)"),
            std::string::npos)
      << failed.output;
  EXPECT_EQ(directory_contents(run / "cg"), before);
  EXPECT_FALSE(fs::exists(run / ".cg.partial"));
}

TEST_F(CgStage, ASecondWriterIsRefused) {
  const int fd = ::open((run / ".cvd.lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);  // as a running cvd holds it
  const auto r = cg("");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("another cvd process is writing this run directory"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(run / "cg"));
  ::close(fd);
}

}  // namespace
}  // namespace cvd::cg
