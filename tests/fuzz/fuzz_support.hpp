#pragma once
// The fuzz suite's plumbing: its settings (CVD_FUZZ_SEED, CVD_FUZZ_SCALE),
// the corpus, the seed run every binary case starts from, and running cvd
// with a time limit in its own process group.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/test_support.hpp"

namespace cvd::fuzz {

namespace fs = std::filesystem;

using testing_support::read_file;
using testing_support::write_file;

struct Settings {
  std::uint64_t seed = 1;
  double scale = 1;
  int count(int default_count) const {
    return std::max(1, static_cast<int>(std::lround(default_count * scale)));
  }
};

// CVD_FUZZ_SEED (an integer, default 1) and CVD_FUZZ_SCALE (a factor on every
// case count, default 1).
inline const Settings& settings() {
  static const Settings s = [] {
    Settings out;
    if (const char* v = std::getenv("CVD_FUZZ_SEED")) out.seed = std::strtoull(v, nullptr, 10);
    if (const char* v = std::getenv("CVD_FUZZ_SCALE")) {
      const double f = std::strtod(v, nullptr);
      if (std::isfinite(f) && f > 0) out.scale = f;
    }
    std::cout << "fuzz: seed " << out.seed << ", scale " << out.scale
              << " (CVD_FUZZ_SEED, CVD_FUZZ_SCALE)" << std::endl;
    return out;
  }();
  return s;
}

inline fs::path corpus_dir() { return fs::path(CVD_SOURCE_DIR) / "tests" / "fuzz" / "corpus"; }

// The files of corpus/<sub>, sorted by name (the cases do not depend on the
// directory's order).
inline std::vector<fs::path> corpus_files(const std::string& sub) {
  std::vector<fs::path> out;
  if (fs::is_directory(corpus_dir() / sub))
    for (const auto& e : fs::directory_iterator(corpus_dir() / sub)) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

inline std::vector<fs::path> regression_inputs(const std::string& kind) {
  return corpus_files("regressions/" + kind);
}

inline fs::path work_root() {
  static const fs::path root = [] {
    const fs::path r = fs::temp_directory_path() / ("cvd_fuzz_" + std::to_string(getpid()));
    fs::remove_all(r);
    fs::create_directories(r);
    return r;
  }();
  return root;
}

inline fs::path fresh_case_dir(const std::string& name) {
  const fs::path dir = work_root() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

struct Outcome {
  bool exited = false, timed_out = false;
  int status = -1, signal = 0;
  std::string output;  // stdout and stderr together
};

// Runs CVD_BINARY with args, stdin /dev/null, output to `out_file`. It is
// stopped after `cpu_seconds` of CPU time (RLIMIT_CPU: the same work on a
// loaded machine and a quiet one), or, as a last resort, after 60 times that
// in wall time; either counts as timed out. Its process group (cvd and what
// it started) is killed when it ends.
inline Outcome run_cvd(const std::vector<std::string>& args, double cpu_seconds, const fs::path& out_file) {
  const double timeout_seconds = 60 * cpu_seconds;
  std::vector<std::string> argv = {CVD_BINARY};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> cargs;
  for (auto& a : argv) cargs.push_back(a.data());
  cargs.push_back(nullptr);
  Outcome r;
  const pid_t pid = fork();
  if (pid < 0) return r;
  if (pid == 0) {
    setpgid(0, 0);
    const rlim_t cpu = static_cast<rlim_t>(std::ceil(cpu_seconds));
    const rlimit limit{cpu, cpu + 2};
    setrlimit(RLIMIT_CPU, &limit);
    const int in = open("/dev/null", O_RDONLY);
    const int out = open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(in, STDIN_FILENO);
    dup2(out, STDOUT_FILENO);
    dup2(out, STDERR_FILENO);
    execv(cargs[0], cargs.data());
    _exit(127);
  }
  setpgid(pid, pid);
  const auto t0 = std::chrono::steady_clock::now();
  int status = 0;
  for (;;) {
    const pid_t w = waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout_seconds) {
      kill(-pid, SIGKILL);
      waitpid(pid, &status, 0);
      r.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  kill(-pid, SIGKILL);  // anything of its group still running
  r.exited = !r.timed_out && WIFEXITED(status);
  if (r.exited) r.status = WEXITSTATUS(status);
  if (!r.timed_out && WIFSIGNALED(status)) {
    r.signal = WTERMSIG(status);
    if (r.signal == SIGXCPU) r.timed_out = true;  // the CPU limit, not a crash
  }
  r.output = read_file(out_file);
  return r;
}

// Runs cvd for the seed run; fails the test on a non-zero exit.
inline void run_or_fail(const std::vector<std::string>& args, const fs::path& dir) {
  const Outcome r = run_cvd(args, 300, dir / "prepare.out");
  if (!r.exited || r.status != 0) {
    std::ostringstream cmd;
    for (const auto& a : args) cmd << " " << a;
    throw std::runtime_error("preparing the fuzz seed run: cvd" + cmd.str() + " failed (" +
                             (r.exited ? "exit " + std::to_string(r.status)
                              : r.timed_out ? std::string("time limit")
                                            : "signal " + std::to_string(r.signal)) +
                             "):\n" + r.output);
  }
}

// The seed run every run-directory case copies from, made from the corpus's
// tiny scene: a whole `cvd run` (dem/, cg/, fem/, compare/), the settled
// state of a --keep-settled run (source/dem/settled.bin), a killed run's
// partial directory resuming from that state (run/.dem.partial/), and the
// corpus's LAMMPS dumps of the same scene (lammps/).
inline void prepare_seed_run(const fs::path& dir) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path scene = dir / "scene.toml";
  fs::copy_file(corpus_dir() / "seed_run" / "scene.toml", scene);
  run_or_fail({"run", scene.string(), "-o", dir.string(), "--no-fem-variants"}, dir);
  run_or_fail({"dem", scene.string(), "-o", (dir / "source").string(), "-j", "1", "--keep-settled"}, dir);
  fs::create_directories(dir / "run" / ".dem.partial");
  fs::copy_file(dir / "source" / "dem" / "settled.bin", dir / "run" / ".dem.partial" / "checkpoint.bin");
  fs::copy_file(dir / "source" / "dem" / "initial.snap", dir / "run" / ".dem.partial" / "initial.snap");
  fs::copy(corpus_dir() / "seed_run" / "lammps", dir / "lammps", fs::copy_options::recursive);
  fs::remove(dir / "prepare.out");
  std::ofstream(dir / "ready") << "ready\n";
}

// The seed run: CVD_FUZZ_SEED_RUN (made by the ctest fixture `fuzz.seed_run`)
// or, when the suite is run by hand, one made here.
inline const fs::path& seed_run() {
  static const fs::path dir = [] {
    if (const char* v = std::getenv("CVD_FUZZ_SEED_RUN"); v && fs::exists(fs::path(v) / "ready")) return fs::path(v);
    const fs::path d = work_root() / "seed_run";
    prepare_seed_run(d);
    return d;
  }();
  return dir;
}

}  // namespace cvd::fuzz
