// `cvd fem` end to end: two MPI ranks give the same sampled stresses,
// displacements and base tractions as one rank (to 1e-8 of each file's
// largest value), in either formulation; the run directory holds the contract's files; a solver
// that does not converge is a failure (exit 1), not a result.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include "app/mpi_launch.hpp"
#include "tests/support/test_support.hpp"

namespace {

namespace fs = std::filesystem;

std::string scene_file(const std::string& name, const std::string& extra) {
  const std::string path = ::testing::TempDir() + "/" + name + ".toml";
  std::ofstream(path) << "[box]\nn = 3\nlayers = 6\n[load]\nforce = 3\n"
                         "[cg]\nspacing = 0.2\nside_walls = true\nlayers = [2]\n"
                         "[fem]\nsolver = \"cg-amg\"\ntolerance = 1e-12\n"
                      << extra;
  return path;
}

int run(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}


// `cvd fem` on one and on two ranks; returns the two run directories.
std::pair<std::string, std::string> run_one_and_two_ranks(const std::string& name, const std::string& extra) {
  const std::string scene = scene_file(name, extra);
  const std::string one = ::testing::TempDir() + "/" + name + "_one", two = ::testing::TempDir() + "/" + name + "_two";
  fs::remove_all(one);
  fs::remove_all(two);
  EXPECT_EQ(run(std::string(CVD_BINARY) + " fem " + scene + " -o " + one + " > /dev/null"), 0);
  EXPECT_EQ(run(cvd::app::mpi_launch_shell(2) + CVD_BINARY + " fem " + scene + " -o " + two + " > /dev/null"), 0);
  return {one, two};
}

void expect_same_files(const std::string& one, const std::string& two) {
  for (const char* f : {"base.csv", "layer_2.csv", "side_xlo.csv", "side_yhi.csv", "slice_y0.csv",
                        "slice_y0_displacement.csv", "base_traction.csv", "smoothed_base.csv",
                        "smoothed_side_xlo.csv"}) {
    SCOPED_TRACE(f);
    std::string h1, h2;
    const auto a = cvd::testing_support::read_numeric_csv(fs::path(one) / "fem" / f, &h1);
    const auto b = cvd::testing_support::read_numeric_csv(fs::path(two) / "fem" / f, &h2);
    EXPECT_EQ(h1, h2);
    ASSERT_EQ(a.size(), b.size());
    ASSERT_GT(a.size(), 10u);
    const std::size_t first_value = std::string(f) == "base_traction.csv" ? 2 : 3;
    double scale = 0, diff = 0;
    for (std::size_t k = 0; k < a.size(); ++k)
      for (std::size_t c = 0; c < a[k].size(); ++c) {
        if (c < first_value) {
          EXPECT_NEAR(a[k][c], b[k][c], 1e-9);  // the same points
        } else {
          scale = std::max(scale, std::abs(a[k][c]));
          diff = std::max(diff, std::abs(a[k][c] - b[k][c]));
        }
      }
    EXPECT_GT(scale, 0);
    EXPECT_LE(diff, 1e-8 * scale);
  }
}

TEST(CvdFem, TwoRanksMatchOneRank) {
  const auto [one, two] = run_one_and_two_ranks("fem", "");
  expect_same_files(one, two);
  EXPECT_EQ(cvd::testing_support::read_numeric_csv(fs::path(one) / "fem" / "base.csv", nullptr).size(),
            cvd::testing_support::read_numeric_csv(fs::path(two) / "fem" / "base.csv", nullptr).size());
  std::string header;
  cvd::testing_support::read_numeric_csv(fs::path(one) / "fem" / "base.csv", &header);
  EXPECT_EQ(header, "x,y,z,s_xx,s_yy,s_zz,s_xy,s_xz,s_yz");
  for (const char* f : {"summary.json", "solution.pvtu", "solution_0.vtu"})
    EXPECT_TRUE(fs::exists(fs::path(one) / "fem" / f)) << f;
  EXPECT_TRUE(fs::exists(fs::path(two) / "fem" / "solution_1.vtu"));
}

// The mixed formulation (chosen by "auto" at nu = 0.45): the same on two
// ranks as on one, its block-preconditioned GMRES included.
TEST(CvdFem, MixedFormulationTwoRanksMatchOneRank) {
  const auto [one, two] = run_one_and_two_ranks(
      "fem_mixed", "nu = 0.45\nformulation = \"auto\"\nelement_size = 1.5\nload_element_size = 0.5\n");
  expect_same_files(one, two);
  std::ifstream summary(fs::path(one) / "fem" / "summary.json");
  std::stringstream ss;
  ss << summary.rdbuf();
  EXPECT_NE(ss.str().find("\"formulation\": \"mixed\""), std::string::npos) << ss.str();
  EXPECT_NE(ss.str().find("\"solver\": \"gmres-block\""), std::string::npos);
  EXPECT_TRUE(fs::exists(fs::path(two) / "fem" / "solution_1.vtu"));
}

TEST(CvdFem, NonConvergenceIsAFailure) {
  const std::string scene = scene_file("no_convergence", "max_iterations = 2\n");
  const std::string dir = ::testing::TempDir() + "/fem_fail";
  fs::remove_all(dir);
  EXPECT_EQ(run(std::string(CVD_BINARY) + " fem " + scene + " -o " + dir + " 2> " + dir + ".err > /dev/null"), 1);
  // Nothing under the stage's final names, nor its scene; its temporary directory removed.
  EXPECT_FALSE(fs::exists(fs::path(dir) / "fem"));
  EXPECT_FALSE(fs::exists(fs::path(dir) / "scene.resolved.toml"));
  EXPECT_FALSE(fs::exists(fs::path(dir) / ".fem.partial"));
  std::ifstream err(dir + ".err");
  std::stringstream ss;
  ss << err.rdbuf();
  EXPECT_NE(ss.str().find("did not converge"), std::string::npos) << ss.str();
}

}  // namespace
