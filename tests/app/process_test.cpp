// How cvd speaks of processes that end abnormally: a stage child killed by
// a signal is named by the signal, and cvd itself interrupted says so.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "process/child_process.hpp"

namespace {

int status_of_child(void (*body)()) {
  const pid_t pid = fork();
  if (pid == 0) {
    body();
    _exit(0);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

TEST(ProcessStatus, AnAbortedChildIsNamedByItsSignal) {
  const int aborted = status_of_child([] {
    signal(SIGABRT, SIG_DFL);
    raise(SIGABRT);
  });
  EXPECT_EQ(cvd::process::describe_wait_status(aborted), "killed by signal SIGABRT (Aborted)");
  const int exited = status_of_child([] { _exit(3); });
  EXPECT_EQ(cvd::process::describe_wait_status(exited), "exit 3");
}

TEST(ProcessStatus, InterruptedCvdSaysSoAndExitsWith130) {
  // The default scene settles for minutes: SIGINT arrives while it runs.
  const std::string dir = ::testing::TempDir() + "cvd_sigint_" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/scene.toml") << "name = \"slow\"\n";
  const std::string err = dir + "/stderr";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int fd = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, STDERR_FILENO);
    const int null = open("/dev/null", O_WRONLY);
    dup2(null, STDOUT_FILENO);
    execl(CVD_BINARY, CVD_BINARY, "dem", (dir + "/scene.toml").c_str(), "-o", (dir + "/run").c_str(), "-j", "1",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Interrupted once it is running (it has written its directory).
  const auto t0 = std::chrono::steady_clock::now();
  while (!std::filesystem::exists(dir + "/run/.dem.partial") && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << cvd::process::describe_wait_status(status);
  EXPECT_EQ(WEXITSTATUS(status), 130);
  std::stringstream text;
  text << std::ifstream(err).rdbuf();
  EXPECT_NE(text.str().find("cvd: interrupted by SIGINT"), std::string::npos) << text.str();
  EXPECT_FALSE(std::filesystem::exists(dir + "/run/dem/final.snap"));
  std::filesystem::remove_all(dir);
}

}  // namespace
