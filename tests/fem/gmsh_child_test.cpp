// gmsh dies with cvd: `cvd fem` killed by SIGKILL, or terminated by SIGTERM,
// while gmsh meshes leaves no gmsh of that run behind. The gmsh is found through /proc as a
// descendant of that cvd (its pid and start time, so a reused pid is not
// mistaken for it), not by name alone.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>

namespace {

namespace fs = std::filesystem;

struct ProcStat {
  std::string comm;
  char state = '?';
  pid_t ppid = 0;
  unsigned long long start_time = 0;
};

// /proc/PID/stat: "pid (comm) state ppid ... starttime (field 22)".
std::optional<ProcStat> proc_stat(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto open = text.find('('), close = text.rfind(')');
  if (!in.good() && text.empty()) return std::nullopt;
  if (open == std::string::npos || close == std::string::npos) return std::nullopt;
  ProcStat s;
  s.comm = text.substr(open + 1, close - open - 1);
  std::istringstream rest(text.substr(close + 2));
  std::string field;
  rest >> s.state >> s.ppid;
  for (int k = 5; k < 22 && rest >> field; ++k) {
  }
  rest >> s.start_time;
  return s;
}

bool descends_from(pid_t pid, pid_t ancestor) {
  for (int depth = 0; depth < 16 && pid > 1; ++depth) {
    const auto s = proc_stat(pid);
    if (!s) return false;
    if (s->ppid == ancestor) return true;
    pid = s->ppid;
  }
  return false;
}

// A gmsh process below `ancestor`, if one runs now.
std::optional<std::pair<pid_t, unsigned long long>> gmsh_below(pid_t ancestor) {
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(name));
    const auto s = proc_stat(pid);
    if (s && s->comm == "gmsh" && descends_from(pid, ancestor)) return std::make_pair(pid, s->start_time);
  }
  return std::nullopt;
}

bool still_runs(pid_t pid, unsigned long long start_time) {
  const auto s = proc_stat(pid);
  return s && s->start_time == start_time && s->state != 'Z' && s->state != 'X';
}

// Starts `cvd fem` on a scene that meshes for seconds, sends `sig` to cvd
// alone while gmsh runs, and checks that the gmsh is gone within 5 s.
// Returns cvd's wait status.
int kill_cvd_while_meshing(int sig) {
  const std::string dir = ::testing::TempDir() + "cvd_gmsh_kill_" + std::to_string(getpid()) + "_" + std::to_string(sig);
  fs::remove_all(dir);
  fs::create_directories(dir);
  // A mesh fine enough that gmsh works for seconds (about 3 s alone).
  std::ofstream(dir + "/scene.toml") << "[box]\nn = 3\nlayers = 6\n"
                                     << "[fem]\nelement_size = 0.3\nload_element_size = 0.05\n";
  const pid_t cvd = fork();
  if (cvd < 0) {
    ADD_FAILURE() << "fork failed";
    return -1;
  }
  if (cvd == 0) {
    const int null = open("/dev/null", O_WRONLY);
    dup2(null, STDOUT_FILENO);
    dup2(null, STDERR_FILENO);
    execl(CVD_BINARY, CVD_BINARY, "fem", (dir + "/scene.toml").c_str(), "-o", (dir + "/run").c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  std::optional<std::pair<pid_t, unsigned long long>> gmsh;
  const auto t0 = std::chrono::steady_clock::now();
  while (!gmsh && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60)) {
    int status = 0;
    if (waitpid(cvd, &status, WNOHANG) == cvd) {
      ADD_FAILURE() << "cvd fem ended before gmsh was seen (status " << status << ")";
      return status;
    }
    gmsh = gmsh_below(cvd);
    if (!gmsh) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!gmsh) {
    kill(cvd, SIGKILL);
    waitpid(cvd, nullptr, 0);
    ADD_FAILURE() << "no gmsh below cvd fem within 60 s";
    return -1;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_TRUE(still_runs(gmsh->first, gmsh->second)) << "gmsh finished before cvd was killed: the mesh is too coarse";
  kill(cvd, sig);
  int status = 0;
  waitpid(cvd, &status, 0);
  bool gone = false;
  for (int k = 0; k < 250 && !gone; ++k) {
    gone = !still_runs(gmsh->first, gmsh->second);
    if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(gone) << "gmsh (pid " << gmsh->first << ") still runs 5 s after its cvd was killed";
  if (!gone) kill(gmsh->first, SIGKILL);
  fs::remove_all(dir);
  return status;
}

TEST(GmshChild, DiesWhenCvdIsKilledWhileMeshing) {
  if (std::string(CVD_GMSH).empty()) GTEST_SKIP() << "no gmsh executable configured";
  const int status = kill_cvd_while_meshing(SIGKILL);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << status;
}

// SIGTERM sent to cvd alone (gmsh runs in its own process group): gmsh
// ends with it, whether cvd's handler ends gmsh's group and exits 143 or
// cvd dies of the signal (MPI's initialisation may take the handler over)
// and the kernel's parent-death signal ends gmsh.
TEST(GmshChild, DiesWhenCvdIsTerminatedWhileMeshing) {
  if (std::string(CVD_GMSH).empty()) GTEST_SKIP() << "no gmsh executable configured";
  const int status = kill_cvd_while_meshing(SIGTERM);
  EXPECT_TRUE((WIFEXITED(status) && WEXITSTATUS(status) == 143) || (WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM))
      << status;
}

}  // namespace
