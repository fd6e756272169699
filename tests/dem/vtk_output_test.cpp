// ParaView files are written whole or not at all: on a disk that fills up
// (here a file-size limit, RLIMIT_FSIZE) the writer fails, and neither the
// file nor its temporary name is left behind.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

#include "dem/dem_output.hpp"
#include "lammps_support.hpp"

namespace cvd::dem {
namespace {

namespace fs = std::filesystem;

Snapshot many_particles(std::size_t n) {
  Snapshot s;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = static_cast<double>(i);
    s.position.push_back({x, 0.5 * x, 0.25 * x});
    s.velocity.push_back({0, 0, 0});
    s.omega.push_back({0, 0, 0});
    s.force.push_back({0, 0, -1});
    s.torque.push_back({0, 0, 0});
    s.radius.push_back(0.5);
    s.mass.push_back(1);
  }
  return s;
}

TEST(VtkOutput, ACutShortWriteLeavesNoFile) {
  const auto dir = testing::fresh_dir("vtk_full");
  const std::string path = dir + "/particles_final.vtp";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    signal(SIGXFSZ, SIG_IGN);  // writes past the limit fail with EFBIG, as on a full disk
    rlimit limit{16384, 16384};
    setrlimit(RLIMIT_FSIZE, &limit);
    const Snapshot s = many_particles(5000);  // several hundred kB
    try {
      write_particles_vtp(path, s, s);
    } catch (const std::exception&) {
      _exit(3);  // refused, as it should be
    }
    _exit(0);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 3) << "the cut-short write was reported as a success";
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cvd::dem
