// `cvd study --lammps DIR` and `--collect DIR` end to end on a two-run study
// of a 72-particle box (one of its sites vacant, no FEM): the decks run with
// Debian's lmp through the exported loop script under `mpirun -np 2`, the
// collect makes the study page from their dumps, and each run's F_B/F_app
// agrees with `cvd study` of the same file (cvd's own DEM) to the tolerance
// the LAMMPS agreement tests accept for the base force (1e-8 relative,
// tests/dem/lammps_compare_test.cpp). The Slurm script runs its array task's
// deck (srun stood in for by a script that runs lmp serially); a missing
// dump makes the collect exit 2 naming it, with nothing written.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "build_info.hpp"
#include "tests/support/test_support.hpp"

namespace {
namespace fs = std::filesystem;
using nlohmann::json;
constexpr auto& run = cvd::testing_support::run_command;

// The protocol tolerances of the LAMMPS agreement tests (small_protocol):
// both codes stop at the same convergence check.
const char* tiny_scene =
    "name = \"tiny\"\n"
    "[box]\nn = 3\nlayers = 4\nvacancy_fraction = 0.014\nvacancy_seed = 5\n"
    "[load]\nforce = 5\n"
    "[dem]\nsettle_ke_tol = 1e-10\nrelax_ke_tol = 1e-10\nforce_tol = 1e-3\ncheck_every = 500\n"
    "max_steps = 100000\nthreads = 1\n"
    "[cg]\nspacing = 0.25\n"
    "[fem]\nenabled = false\n";
const char* study_file = "scene = \"tiny.toml\"\nsweep = \"contact.mu\"\nvalues = [0.0, 1.0]\n";

using cvd::testing_support::read_file;

bool have_tools() {
  const std::string lmp = CVD_LAMMPS, mpi = cvd::build::mpiexec;
  return !lmp.empty() && lmp.find("NOTFOUND") == std::string::npos && !mpi.empty() &&
         mpi.find("NOTFOUND") == std::string::npos;
}

class StudyCluster : public ::testing::Test {
 protected:
  void SetUp() override {
    work_ = fs::temp_directory_path() / ("cvd_study_cluster_test_" + std::to_string(getpid()));
    fs::remove_all(work_);
    fs::create_directories(work_);
    std::ofstream(work_ / "tiny.toml") << tiny_scene;
    std::ofstream(work_ / "study.toml") << study_file;
  }
  void TearDown() override { fs::remove_all(work_); }
  cvd::testing_support::CommandResult cvd(const std::string& args) {
    return run("cd " + work_.string() + " && timeout 600 " + std::string(CVD_BINARY) + " " + args);
  }
  fs::path work_;
};

double dem_ratio(const json& study_run) { return study_run["metrics"]["dem"]["fitted_force_over_applied"].get<double>(); }

TEST_F(StudyCluster, ExportRunCollectMatchesCvdsOwnStudy) {
  if (!have_tools()) GTEST_SKIP() << "no lmp or mpirun: the LAMMPS export cannot be run here";
  const auto own = cvd("study study.toml -o own");
  ASSERT_EQ(own.status, 0) << own.output;

  const auto exported = cvd("study study.toml --lammps cluster --np 2");
  ASSERT_EQ(exported.status, 0) << exported.output;
  const fs::path cluster = work_ / "cluster";
  EXPECT_EQ(read_file(cluster / "runs.txt"), "contact_mu_0\ncontact_mu_1\n");
  for (const char* r : {"contact_mu_0", "contact_mu_1"}) {
    // 72 sites, round(0.014 x 72) = 1 vacancy: the deck carries 71 atoms.
    EXPECT_NE(read_file(cluster / r / "data.cvd").find("\n71 atoms\n"), std::string::npos) << r;
    EXPECT_TRUE(fs::is_regular_file(cluster / r / "in.cvd"));
    EXPECT_TRUE(fs::is_regular_file(cluster / r / "scene.resolved.toml"));
  }
  const std::string slurm = read_file(cluster / "slurm_array.sh");
  EXPECT_NE(slurm.find("#SBATCH --array=0-1\n"), std::string::npos) << slurm;
  EXPECT_NE(slurm.find("#SBATCH --ntasks=2\n"), std::string::npos) << slurm;
  EXPECT_FALSE(fs::exists(cluster / "study.json"));  // an export runs nothing

  // A second export to run the Slurm script's array task 1 on.
  ASSERT_EQ(cvd("study study.toml --lammps slurm").status, 0);
  std::ofstream(work_ / "srun") << "#!/bin/sh\nexec \"$@\"\n";
  fs::permissions(work_ / "srun", fs::perms::owner_all);
  const auto task = run("cd " + work_.string() + " && PATH=" + work_.string() + ":$PATH LMP=" + CVD_LAMMPS +
                        " SLURM_ARRAY_TASK_ID=1 SLURM_SUBMIT_DIR=" + (work_ / "slurm").string() +
                        " timeout 300 bash slurm/slurm_array.sh");
  ASSERT_EQ(task.status, 0) << task.output;
  EXPECT_TRUE(fs::is_regular_file(work_ / "slurm" / "contact_mu_1" / "final_walls.dump"));
  EXPECT_TRUE(fs::is_regular_file(work_ / "slurm" / "contact_mu_1" / "lammps.done"));
  EXPECT_FALSE(fs::exists(work_ / "slurm" / "contact_mu_0" / "final_walls.dump"));

  // The workstation's loop, two ranks per run.
  const auto loop = run("cd " + work_.string() + " && NP=2 timeout 600 sh cluster/run_all.sh");
  ASSERT_EQ(loop.status, 0) << loop.output;
  for (const char* r : {"contact_mu_0", "contact_mu_1"})
    EXPECT_TRUE(fs::is_regular_file(cluster / r / "lammps.done")) << r << "\n" << loop.output;
  // Rerun: both runs are done and skipped.
  const auto again = run("cd " + work_.string() + " && sh cluster/run_all.sh");
  EXPECT_EQ(again.status, 0);
  EXPECT_NE(again.output.find("contact_mu_1: done before"), std::string::npos) << again.output;

  // A missing dump: exit 2 naming it, and nothing written.
  fs::copy(cluster, work_ / "broken", fs::copy_options::recursive);
  fs::remove(work_ / "broken" / "contact_mu_1" / "final_pairs.dump");
  const auto broken = cvd("study study.toml --collect broken");
  EXPECT_EQ(broken.status, 2) << broken.output;
  EXPECT_NE(broken.output.find("error: broken/contact_mu_1/final_pairs.dump: missing"), std::string::npos)
      << broken.output;
  EXPECT_FALSE(fs::exists(work_ / "broken" / "study.json"));
  EXPECT_FALSE(fs::exists(work_ / "broken" / "contact_mu_0" / "cg"));

  const auto collected = cvd("study study.toml --collect cluster");
  ASSERT_EQ(collected.status, 0) << collected.output;
  EXPECT_TRUE(fs::is_regular_file(cluster / "study.html"));
  const json mine = json::parse(read_file(work_ / "own" / "study.json"));
  const json theirs = json::parse(read_file(cluster / "study.json"));
  EXPECT_EQ(theirs["dem_source"], "LAMMPS");
  EXPECT_EQ(mine["dem_source"], "cvd");
  ASSERT_EQ(theirs["runs"].size(), 2u);
  ASSERT_EQ(mine["runs"].size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const double a = dem_ratio(mine["runs"][k]), b = dem_ratio(theirs["runs"][k]);
    std::printf("mu = %g: F_B/F_app cvd %.15g, LAMMPS %.15g (relative difference %.3g)\n",
                theirs["runs"][k]["value"].get<double>(), a, b, std::fabs(a - b) / std::fabs(a));
    EXPECT_EQ(mine["runs"][k]["value"], theirs["runs"][k]["value"]);
    EXPECT_GT(a, 0.1);  // a real base force, not an empty map
    EXPECT_LT(std::fabs(a - b), 1e-8 * std::fabs(a)) << "run " << k;
    EXPECT_EQ(mine["runs"][k]["metrics"]["dem"]["shape_class"], theirs["runs"][k]["metrics"]["dem"]["shape_class"]);
  }
}

// Bad requests exit 2 and write nothing: an export over a directory that is
// not one, --lammps with --dry-run or -o, a collect of runs never run.
TEST_F(StudyCluster, RefusesWhatItCannotDoWithoutWriting) {
  fs::create_directories(work_ / "other");
  std::ofstream(work_ / "other" / "notes.txt") << "mine\n";
  const auto over = cvd("study study.toml --lammps other");
  EXPECT_EQ(over.status, 2) << over.output;
  EXPECT_NE(over.output.find("other: not empty and not a study's LAMMPS export"), std::string::npos) << over.output;
  EXPECT_FALSE(fs::exists(work_ / "other" / "runs.txt"));
  EXPECT_EQ(cvd("study study.toml --lammps x --dry-run").status, 2);
  EXPECT_EQ(cvd("study study.toml --lammps x -o y").status, 2);
  EXPECT_FALSE(fs::exists(work_ / "x"));
  // An export whose decks have not run: the first run's first dump is named.
  ASSERT_EQ(cvd("study study.toml --lammps fresh").status, 0);
  const auto early = cvd("study study.toml --collect fresh");
  EXPECT_EQ(early.status, 2) << early.output;
  EXPECT_NE(early.output.find("fresh/contact_mu_0/initial_atoms.dump: missing"), std::string::npos) << early.output;
  EXPECT_FALSE(fs::exists(work_ / "fresh" / "study.json"));
}

}  // namespace
