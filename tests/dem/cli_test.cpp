// `cvd dem` and `cvd lammps` end to end: the run directory, exit statuses,
// and checkpoints that survive SIGKILL and resume to the same bits.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <thread>

#include "dem/checkpoint.hpp"
#include "dem/snapshot_io.hpp"
#include "dem/lammps_dump.hpp"
#include "lammps_support.hpp"
#include "tests/support/test_support.hpp"

namespace cvd::dem {
namespace {

namespace fs = std::filesystem;

using testing_support::read_file;

std::string write_scene(const std::string& dir, const std::string& text) {
  return testing_support::write_file(dir + "/scene.toml", text);
}

// The exit status of `cvd ARGS` (its output is not looked at).
int run_cvd(const std::string& args) {
  return testing_support::run_command(std::string(CVD_BINARY) + " " + args).status;
}

const char* small = R"(
[box]
n = 3
layers = 3
[load]
force = 2
[dem]
settle_ke_tol = 1e-12
relax_ke_tol = 1e-12
force_tol = 1e-4
check_every = 200
checkpoint_every = 200
)";

TEST(DemCli, WritesTheRunDirectory) {
  const auto dir = testing::fresh_dir("cli_run");
  const auto scene = write_scene(dir, small);
  ASSERT_EQ(run_cvd("dem " + scene + " -o " + dir + "/run"), 0);
  for (const char* f : {"scene.resolved.toml", "dem/initial.snap", "dem/final.snap",
                        "dem/summary.json", "dem/particles.pvd", "dem/particles_initial.vtp",
                        "dem/particles_final.vtp", "dem/contacts_final.vtp"})
    EXPECT_TRUE(fs::exists(fs::path(dir) / "run" / f)) << f;
  EXPECT_FALSE(fs::exists(fs::path(dir) / "run/dem/checkpoint.bin"));
  EXPECT_FALSE(fs::exists(fs::path(dir) / "run/.dem.partial"));
  const auto fin = read_snapshot(dir + "/run/dem/final.snap");
  EXPECT_EQ(fin.size(), 54u);
  EXPECT_GT(fin.contacts.size(), 100u);
  const auto j = nlohmann::json::parse(std::ifstream(dir + "/run/dem/summary.json"));
  EXPECT_EQ(j["particles"], 54);
  // The base receives the weight and the load: 54 + 2 mg, downwards.
  // The walls together receive the weight and the load, 54 + 2 mg, downwards.
  double fz = 0;
  for (const char* w : {"base", "xlo", "xhi", "ylo", "yhi"})
    fz += j["wall_forces"][w]["final"][2].get<double>();
  EXPECT_NEAR(fz, -56.0, 1e-2);
  EXPECT_LT(j["max_residual_force"].get<double>(), 2e-4);
}

TEST(DemCli, BlowUpExitsWithStatusOneAndWritesNoResult) {
  const auto dir = testing::fresh_dir("cli_blowup");
  // Contacts far too soft for the load: the loaded particles sink by more
  // than 5% of d.
  const auto scene = write_scene(dir, "[box]\nn = 3\nlayers = 3\n[load]\nforce = 500\n"
                                      "[contact]\nkn = 2000\nkt = 2000\ngamma_n = 5\n"
                                      "[dem]\nsettle_ke_tol = 1e-8\nforce_tol = 1e-2\n");
  EXPECT_EQ(run_cvd("dem " + scene + " -o " + dir + "/run"), 1);
  EXPECT_FALSE(fs::exists(fs::path(dir) / "run/dem/final.snap"));
  EXPECT_FALSE(fs::exists(fs::path(dir) / "run/dem/summary.json"));
}

TEST(DemCli, BlowUpInsideTheThreadedStepsExitsOneWithItsMessage) {
  // load.force = 1e9 flings the loaded particles out of the box: the failure
  // is found by the list rebuild inside the parallel steps.
  const auto dir = testing::fresh_dir("cli_huge_load");
  const auto scene = write_scene(dir, "[box]\nn = 3\nlayers = 3\n[load]\nforce = 1e9\n"
                                      "[dem]\nsettle_ke_tol = 1e-6\nforce_tol = 1e-2\n");
  const auto r = testing_support::run_command(std::string(CVD_BINARY) + " dem " + scene + " -o " + dir + "/run -j 2");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("failed: dem: a particle left the box"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("terminate"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(fs::path(dir) / "run/dem/final.snap"));
}

TEST(DemCli, TimeStepAboveTheBoundIsRefusedBeforeRunning) {
  const auto dir = testing::fresh_dir("cli_dt");
  const auto scene = write_scene(dir, "[dem]\ndt = 0.01\n");
  EXPECT_EQ(run_cvd("dem " + scene + " -o " + dir + "/run"), 2);
  EXPECT_FALSE(fs::exists(fs::path(dir) / "run"));
}

// Starts `cvd dem`, waits until `ready` holds, kills it with SIGKILL.
void kill_when(const std::string& scene, const std::string& out, const std::function<bool()>& ready) {
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(CVD_BINARY, CVD_BINARY, "dem", scene.c_str(), "-o", out.c_str(), "-j", "2",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto t0 = std::chrono::steady_clock::now();
  while (!ready() && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
}

TEST(DemCli, KilledRunResumesToTheSameFinalStateBitForBit) {
  const auto dir = testing::fresh_dir("cli_resume");
  const auto scene = write_scene(dir, small);
  ASSERT_EQ(run_cvd("dem " + scene + " -o " + dir + "/whole -j 2"), 0);

  const fs::path cut = fs::path(dir) / "cut";
  const fs::path ck = cut / ".dem.partial/checkpoint.bin";
  // Killed once while settling (after a checkpoint), once while relaxing.
  kill_when(scene, cut.string(), [&] { return fs::exists(ck); });
  EXPECT_FALSE(fs::exists(cut / "dem/final.snap"));
  kill_when(scene, cut.string(), [&] {
    return fs::exists(cut / ".dem.partial/initial.snap") && fs::exists(ck) &&
           fs::last_write_time(ck) > fs::last_write_time(cut / ".dem.partial/initial.snap");
  });
  ASSERT_EQ(run_cvd("dem " + scene + " -o " + cut.string() + " -j 2"), 0);
  EXPECT_EQ(read_file(cut / "dem/final.snap"), read_file(fs::path(dir) / "whole/dem/final.snap"));
  EXPECT_EQ(read_file(cut / "dem/initial.snap"), read_file(fs::path(dir) / "whole/dem/initial.snap"));
  const auto j = nlohmann::json::parse(std::ifstream(cut / "dem/summary.json"));
  EXPECT_TRUE(j["resumed_from_checkpoint"].get<bool>());
}

TEST(DemCli, RunKilledInsideTheLoadRampResumesToTheSameFinalStateBitForBit) {
  // The ramp's load at each step follows from the global step count, so a
  // run resumed from a checkpoint taken while the load rises takes the same steps.
  const auto dir = testing::fresh_dir("cli_resume_ramp");
  std::string ramped = small;
  ramped.replace(ramped.find("force = 2"), 9, "force = 2\nramp_steps = 40000");
  const auto scene = write_scene(dir, ramped);
  ASSERT_EQ(run_cvd("dem " + scene + " -o " + dir + "/whole -j 2"), 0);

  const fs::path cut = fs::path(dir) / "cut";
  const fs::path ck = cut / ".dem.partial/checkpoint.bin";
  kill_when(scene, cut.string(), [&] {
    return fs::exists(cut / ".dem.partial/initial.snap") && fs::exists(ck) &&
           fs::last_write_time(ck) > fs::last_write_time(cut / ".dem.partial/initial.snap");
  });
  ASSERT_TRUE(fs::exists(ck));
  const Checkpoint taken = read_checkpoint(ck.string());
  ASSERT_EQ(taken.stage, Stage::relax);
  EXPECT_LT(taken.step, taken.settle.end_step + 40000) << "the checkpoint is not inside the ramp";
  ASSERT_EQ(run_cvd("dem " + scene + " -o " + cut.string() + " -j 2"), 0);
  EXPECT_EQ(read_file(cut / "dem/final.snap"), read_file(fs::path(dir) / "whole/dem/final.snap"));
  const auto j = nlohmann::json::parse(std::ifstream(cut / "dem/summary.json"));
  EXPECT_TRUE(j["resumed_from_checkpoint"].get<bool>());
  EXPECT_EQ(j["load"]["ramp_steps"], 40000);
  EXPECT_GE(j["relax"]["steps"].get<long>(), 40000);
}

// `cvd lammps` writes the deck of `scene_text`, lmp runs it, `cvd dem` runs
// the scene: the final states agree to 1e-8 d at the same step.
void deck_matches_cvd(const std::string& name, const std::string& scene_text) {
  const auto dir = testing::fresh_dir(name);
  const auto scene = write_scene(dir, scene_text);
  ASSERT_EQ(run_cvd("lammps " + scene + " -o " + dir + "/deck"), 0);
  ASSERT_EQ(testing::run_lammps(dir + "/deck", 2), 0);
  ASSERT_EQ(run_cvd("dem " + scene + " -o " + dir + "/run -j 1"), 0);
  const auto ours = read_snapshot(dir + "/run/dem/final.snap");
  const auto theirs = read_lammps_stage(dir + "/deck", "final");
  ASSERT_EQ(ours.size(), theirs.size());
  EXPECT_EQ(ours.step, theirs.step);
  double dmax = 0;
  for (std::size_t i = 0; i < ours.size(); ++i)
    for (int k = 0; k < 3; ++k) dmax = std::max(dmax, std::fabs(ours.position[i][k] - theirs.position[i][k]));
  std::printf("%s: final states %ld steps, largest position difference %.3g d\n", name.c_str(),
              static_cast<long>(ours.step), dmax);
  EXPECT_LT(dmax, 1e-8);
}

TEST(LammpsCli, DeckRunsUnderMpirunAndMatchesCvd) {
  if (!testing::have_lammps()) GTEST_SKIP() << "no lmp";
  deck_matches_cvd("cli_lammps", small);
}

TEST(LammpsCli, RampedLoadDeckMatchesCvd) {
  // load.ramp_steps in the deck: fix addforce of a ramp() variable over one
  // run, then the relax; the same load at every step and the same end step.
  if (!testing::have_lammps()) GTEST_SKIP() << "no lmp";
  std::string ramped = small;
  ramped.replace(ramped.find("force = 2"), 9, "force = 2\nramp_steps = 3000");
  deck_matches_cvd("cli_lammps_ramp", ramped);
}

}  // namespace
}  // namespace cvd::dem
