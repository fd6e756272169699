#pragma once
// Child processes tied to cvd's life: every program cvd starts (gmsh, the
// report's python, `cvd run`'s stages, mpiexec) goes through here, so that
// none outlives a cvd killed by any signal, SIGKILL included.
//
// How: the child runs in its own process group, asks the kernel for a signal
// when its parent dies (prctl PR_SET_PDEATHSIG, checked against getppid for a
// parent that died before the request), reads /dev/null, and cvd's SIGINT and
// SIGTERM handler ends the groups of the children still running
// (end_tied_children). The death signal follows the thread that forked: call
// from a thread that lives as long as the child (cvd forks from its main
// thread).
#include <csignal>
#include <string>
#include <vector>

namespace cvd::process {

struct ChildOptions {
  // Sent to the child when cvd dies, and to its process group when cvd is
  // interrupted. SIGKILL for programs with nothing to clean up (gmsh, python);
  // SIGTERM for a child that must pass it on (a cvd stage, mpiexec).
  int death_signal = SIGKILL;
  // Where the child's stdout and stderr go (created or truncated); empty:
  // cvd's own.
  std::string output_file;
};

// Runs argv[0] (a path, no shell, no PATH search) with argv and waits for it;
// returns the wait status (describe_wait_status words it). Throws
// std::runtime_error if it cannot be started at all; a program that cannot
// be executed ends with exit 127.
int run_tied_child(const std::vector<std::string>& argv, const ChildOptions& options = {});

// The same, its stdout and stderr together (at most max_bytes) returned in
// *output (gmsh --version writes to stderr).
int run_tied_child_capturing(const std::vector<std::string>& argv, std::string* output,
                             std::size_t max_bytes = 1 << 16, const ChildOptions& options = {});

// For a signal handler (async-signal-safe): sends each running tied child's
// process group its death signal.
void end_tied_children() noexcept;

// How a child ended, in words: "exit 3", or "killed by signal SIGABRT
// (Aborted)" where a plain number (the shell's 128 + n) would hide it.
std::string describe_wait_status(int status);

}  // namespace cvd::process
