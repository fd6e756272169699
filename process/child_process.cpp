#include "process/child_process.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace cvd::process {
namespace {

// The children running now, for the signal handler: lock-free atomics are
// async-signal-safe. A slot holds a process group id (the child's pid) or 0.
constexpr int max_children = 16;
std::atomic<pid_t> running_groups[max_children];
std::atomic<int> running_signals[max_children];

int claim_slot(pid_t pid, int sig) {
  for (int k = 0; k < max_children; ++k) {
    pid_t empty = 0;
    if (running_groups[k].compare_exchange_strong(empty, pid)) {
      running_signals[k].store(sig);
      return k;
    }
  }
  return -1;  // more than max_children at once: the death signal still ends it
}

void release_slot(int k) {
  if (k >= 0) running_groups[k].store(0);
}

// In the child, between fork and exec: only async-signal-safe calls.
[[noreturn]] void become_tied_child(char* const* argv, pid_t parent, int death_signal, int stdin_fd, int stdout_fd,
                                    int stderr_fd) {
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigaction(SIGINT, &dfl, nullptr);
  sigaction(SIGTERM, &dfl, nullptr);
  setpgid(0, 0);
  if (prctl(PR_SET_PDEATHSIG, death_signal) != 0) _exit(127);
  if (getppid() != parent) _exit(127);  // the parent died before the request
  if (stdin_fd >= 0) dup2(stdin_fd, STDIN_FILENO);
  if (stdout_fd >= 0) dup2(stdout_fd, STDOUT_FILENO);
  if (stderr_fd >= 0) dup2(stderr_fd, STDERR_FILENO);
  execv(argv[0], argv);
  _exit(127);
}

int wait_for(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return status;
}

// Starts the child with stdout and stderr on out_fd (or cvd's own when -1).
// Returns its pid; *slot is its place among the running children.
pid_t start(const std::vector<std::string>& argv, const ChildOptions& options, int out_fd, int* slot) {
  if (argv.empty()) throw std::runtime_error("no program to start");
  std::vector<std::string> copy = argv;
  std::vector<char*> cargs;
  for (auto& a : copy) cargs.push_back(a.data());
  cargs.push_back(nullptr);
  const int null_fd = open("/dev/null", O_RDONLY | O_CLOEXEC);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    if (null_fd >= 0) close(null_fd);
    throw std::runtime_error(fmt::format("cannot start {}: {}", argv[0], std::strerror(errno)));
  }
  if (pid == 0) become_tied_child(cargs.data(), parent, options.death_signal, null_fd, out_fd, out_fd);
  setpgid(pid, pid);  // also here, so the group exists before anything signals it
  *slot = claim_slot(pid, options.death_signal);
  if (null_fd >= 0) close(null_fd);
  return pid;
}

}  // namespace

int run_tied_child(const std::vector<std::string>& argv, const ChildOptions& options) {
  int out_fd = -1;
  if (!options.output_file.empty()) {
    out_fd = open(options.output_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (out_fd < 0)
      throw std::runtime_error(fmt::format("cannot write {}: {}", options.output_file, std::strerror(errno)));
  }
  int slot = -1;
  pid_t pid = 0;
  try {
    pid = start(argv, options, out_fd, &slot);
  } catch (...) {
    if (out_fd >= 0) close(out_fd);
    throw;
  }
  if (out_fd >= 0) close(out_fd);
  const int status = wait_for(pid);
  release_slot(slot);
  return status;
}

int run_tied_child_capturing(const std::vector<std::string>& argv, std::string* output, std::size_t max_bytes,
                             const ChildOptions& options) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0)
    throw std::runtime_error(fmt::format("cannot start {}: {}", argv.empty() ? "" : argv[0], std::strerror(errno)));
  int slot = -1;
  pid_t pid = 0;
  try {
    pid = start(argv, options, fds[1], &slot);
  } catch (...) {
    close(fds[0]);
    close(fds[1]);
    throw;
  }
  close(fds[1]);
  output->clear();
  char buf[4096];
  for (;;) {
    const ssize_t n = read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    if (output->size() < max_bytes)
      output->append(buf, std::min<std::size_t>(static_cast<std::size_t>(n), max_bytes - output->size()));
  }
  close(fds[0]);
  const int status = wait_for(pid);
  release_slot(slot);
  return status;
}

void end_tied_children() noexcept {
  for (int k = 0; k < max_children; ++k) {
    const pid_t group = running_groups[k].load();
    const int sig = running_signals[k].load();
    if (group > 0) kill(-group, sig > 0 ? sig : SIGKILL);
  }
}

std::string describe_wait_status(int status) {
  if (status < 0) return "lost (waitpid failed)";
  if (WIFEXITED(status)) return fmt::format("exit {}", WEXITSTATUS(status));
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    const char* abbrev = sigabbrev_np(sig);
    const char* text = strsignal(sig);
    return fmt::format("killed by signal {}{} ({})", abbrev ? "SIG" : "", abbrev ? abbrev : std::to_string(sig),
                       text ? text : "unknown signal");
  }
  return fmt::format("ended with wait status {}", status);
}

}  // namespace cvd::process
