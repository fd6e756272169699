#pragma once
// How a child process ended, in words: "exit 3", or "killed by signal
// SIGABRT (Aborted)" where a plain number (the shell's 128 + n) would hide it.
#include <fmt/format.h>
#include <sys/wait.h>

#include <cstring>
#include <string>

namespace cvd::app {

inline std::string describe_wait_status(int status) {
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

}  // namespace cvd::app
