// The run-directory contract of `cvd dem` (docs/run_directory.md): results
// appear under their final names only when the stage succeeds, a refused
// stage changes nothing, one writer at a time, and a scene is known by its
// content, not its path.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>

#include "app/scene.hpp"
#include "dem/checkpoint.hpp"
#include "dem/packing.hpp"
#include "lammps_support.hpp"
#include "tests/support/test_support.hpp"

namespace cvd::dem {
namespace {

namespace fs = std::filesystem;
using testing_support::run_command;

const char* quick = "[box]\nn = 2\nlayers = 2\n[load]\nparticles = 1\n[dem]\nsettle_ke_tol = 1e-6\n"
                    "relax_ke_tol = 1e-6\nforce_tol = 1e-2\n";
const char* blows_up = "[box]\nn = 2\nlayers = 2\n[load]\nparticles = 1\nforce = 1e9\n[dem]\n"
                       "settle_ke_tol = 1e-6\nrelax_ke_tol = 1e-6\nforce_tol = 1e-2\n";

using testing_support::directory_contents;
using testing_support::read_file;
using testing_support::write_file;

std::string dem(const std::string& args, int* status) {
  const auto r = run_command(std::string(CVD_BINARY) + " dem " + args);
  *status = r.status;
  return r.output;
}

TEST(RunDirectory, AFailingRunLeavesThePreviousRunWhole) {
  const auto dir = testing::fresh_dir("rundir_fail");
  int st = 0;
  const auto out = dem(write_file(dir + "/a.toml", quick) + " -o " + dir + "/run", &st);
  ASSERT_EQ(st, 0) << out;
  const auto before = directory_contents(dir + "/run");
  dem(write_file(dir + "/b.toml", blows_up) + " -o " + dir + "/run", &st);
  EXPECT_EQ(st, 1);
  // DIR/dem and DIR/scene.resolved.toml are still the first run's, all of them.
  auto after = directory_contents(dir + "/run");
  for (auto it = after.begin(); it != after.end();)
    it = it->first.rfind(".dem.partial", 0) == 0 || it->first == ".cvd.lock" ? after.erase(it) : std::next(it);
  auto first = before;
  first.erase(".cvd.lock");
  EXPECT_EQ(after, first);
  fs::remove_all(dir);
}

TEST(RunDirectory, ARefusedRunChangesNothing) {
  const auto dir = testing::fresh_dir("rundir_refused");
  int st = 0;
  ASSERT_EQ((dem(write_file(dir + "/a.toml", quick) + " -o " + dir + "/run", &st), st), 0);
  const auto before = directory_contents(dir + "/run");
  const auto out = dem(write_file(dir + "/b.toml", std::string(quick) + "[particles]\nmass = 1\n") + " -o " + dir +
                           "/run --settled-from " + dir + "/nowhere",
                       &st);
  EXPECT_EQ(st, 2) << out;
  EXPECT_EQ(directory_contents(dir + "/run"), before);
  EXPECT_FALSE(fs::exists(dir + "/run/.dem.partial"));
  fs::remove_all(dir);
}

TEST(RunDirectory, ASecondWriterIsRefusedWhileTheLockIsHeld) {
  const auto dir = testing::fresh_dir("rundir_lock");
  fs::create_directories(dir + "/run");
  const int fd = ::open((dir + "/run/.cvd.lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);  // as a running cvd holds it
  int st = 0;
  const auto out = dem(write_file(dir + "/a.toml", quick) + " -o " + dir + "/run", &st);
  EXPECT_EQ(st, 2) << out;
  EXPECT_NE(out.find("another cvd process is writing this run directory"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir + "/run/dem"));
  ::close(fd);  // released: the run goes ahead
  EXPECT_EQ((dem(dir + "/a.toml -o " + dir + "/run", &st), st), 0);
  fs::remove_all(dir);
}

TEST(RunDirectory, TheSameSceneByAnotherPathResumesItsCheckpoint) {
  const auto dir = testing::fresh_dir("rundir_path");
  const std::string first = write_file(dir + "/a.toml", quick);
  fs::create_directories(dir + "/copy");
  const std::string second = write_file(dir + "/copy/a.toml", quick);
  // A checkpoint as `cvd dem a.toml` takes it, 200 steps into the settle.
  const app::Scene scene = app::parse_scene_file(first);
  Engine e(scene.dem, fcc_packing(scene.dem), 1);
  e.setup();
  e.run(200);
  fs::create_directories(dir + "/run/.dem.partial");
  write_checkpoint(dir + "/run/.dem.partial/checkpoint.bin",
                   capture_checkpoint(e, app::resolved_scene_toml(scene), Stage::settle, StageSummary{}));
  int st = 0;
  const auto out = dem(second + " -o " + dir + "/run", &st);
  EXPECT_EQ(st, 0) << out;
  EXPECT_NE(out.find("dem: resuming settle at step 200"), std::string::npos) << out;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cvd::dem
