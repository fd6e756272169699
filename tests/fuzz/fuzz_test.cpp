// The fuzz suite: mutated scene files, snapshots, checkpoints, LAMMPS dumps
// and stage files (CSV, JSON, TOML) fed to the commands that read them. Each
// case asserts the contract of docs/run_directory.md, independently of what
// the input was:
//   - cvd ends with exit 0, 1 or 2 (never a signal, 134 or 139);
//   - an exit 2 names a file of the case (its path is in the message);
//   - after a failure no *.tmp file is left, and a refusal (exit 2) leaves
//     every file of the case directory as it was.
// The mutations are deterministic (tests/fuzz/mutator.hpp): CVD_FUZZ_SEED
// picks another sequence, CVD_FUZZ_SCALE multiplies every case count. The
// inputs that once broke a command are replayed unmutated first
// (tests/fuzz/corpus/regressions/). docs/fuzz.md describes the suite.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/fuzz/fuzz_support.hpp"
#include "tests/fuzz/mutator.hpp"

namespace cvd::fuzz {
namespace {

namespace fs = std::filesystem;

// A case directory's files: path -> size and contents' hash (mtime is too coarse
// for "unchanged").
using TreeState = std::map<std::string, std::pair<std::uintmax_t, std::uint64_t>>;

TreeState tree_state(const fs::path& dir) {
  TreeState s;
  if (!fs::exists(dir)) return s;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).string();
    if (e.path().filename() == ".cvd.lock") continue;  // the lock file is created by every writer
    if (e.is_directory()) {
      s[rel + "/"] = {0, 0};
      continue;
    }
    const std::string data = read_file(e.path());
    const std::vector<char> buf(data.begin(), data.end());
    s[rel] = {data.size(), dem::binary_file::fnv1a(buf, 0, buf.size())};
  }
  return s;
}

std::vector<std::string> tmp_files(const fs::path& dir) {
  std::vector<std::string> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().extension() == ".tmp") out.push_back(fs::relative(e.path(), dir).string());
  return out;
}

// How the cases of one kind ended.
struct Tally {
  std::string kind;
  int cases = 0, regressions = 0, exit0 = 0, exit1 = 0, exit2 = 0, timed_out = 0, failures = 0;
  ~Tally() {
    std::cout << "fuzz: " << kind << ": " << cases << " cases (" << regressions << " regression inputs): " << exit0
              << " exit 0, " << exit1 << " exit 1, " << exit2 << " exit 2";
    if (timed_out) std::cout << ", " << timed_out << " stopped at the time limit";
    std::cout << "; " << failures << " failures" << std::endl;
  }
};

// One case: the command run on the case directory, and the contract checked.
struct Case {
  std::string kind, name, description;
  fs::path dir;                    // everything the case reads and writes
  std::vector<std::string> args;   // cvd's arguments
  double cpu_seconds = 30;         // CPU time before it is stopped (SIGXCPU), whatever the machine's load
  bool may_time_out = false;       // a mutated scene may ask for a long (valid) run
};

void check_case(const Case& c, Tally& tally) {
  const TreeState before = tree_state(c.dir);
  const Outcome r = run_cvd(c.args, c.cpu_seconds, c.dir / "cvd.out");
  ++tally.cases;
  std::vector<std::string> problems;
  if (r.timed_out) {
    ++tally.timed_out;
    if (!c.may_time_out) problems.push_back("still running after " + std::to_string(c.cpu_seconds) + " s of CPU time");
  } else if (!r.exited) {
    problems.push_back("killed by signal " + std::to_string(r.signal));
  } else if (r.status == 0) {
    ++tally.exit0;
  } else if (r.status == 1) {
    ++tally.exit1;
  } else if (r.status == 2) {
    ++tally.exit2;
    if (r.output.find(c.dir.string()) == std::string::npos) problems.push_back("exit 2 names no file of the case");
  } else {
    problems.push_back("exit " + std::to_string(r.status));
  }
  if (!r.timed_out && r.exited && r.status != 0) {
    for (const auto& t : tmp_files(c.dir)) problems.push_back("left " + t + " behind");
    if (r.status == 2) {
      TreeState after = tree_state(c.dir);
      after.erase("cvd.out");
      TreeState was = before;
      was.erase("cvd.out");
      for (const auto& [path, state] : after)
        if (!was.count(path)) problems.push_back("the refusal wrote " + path);
        else if (was[path] != state) problems.push_back("the refusal changed " + path);
      for (const auto& [path, state] : was)
        if (!after.count(path)) problems.push_back("the refusal removed " + path);
    }
  }
  if (problems.empty()) {
    fs::remove_all(c.dir);
    return;
  }
  ++tally.failures;
  std::string all;
  for (const auto& p : problems) all += "\n  - " + p;
  std::ostringstream cmd;
  for (const auto& a : c.args) cmd << " " << a;
  ADD_FAILURE() << c.kind << " case " << c.name << " (" << c.description << ")\n  command: cvd" << cmd.str() << all
                << "\n  output:\n" << r.output.substr(0, 4000) << "\n  the case is kept in " << c.dir.string();
}

// ---- the kinds of case ---------------------------------------------------

// Scene files: the corpus's tiny scenes, mutated, to `cvd check`.
TEST(Fuzz, SceneFilesToCheck) {
  const Settings& s = settings();
  Tally tally{"scene -> cvd check"};
  Mutator mutator(s.seed * 1000 + 1);
  for (const auto& reg : regression_inputs("scene_check")) {
    const fs::path dir = fresh_case_dir("scene_check_reg");
    fs::copy_file(reg, dir / "scene.toml");
    ++tally.regressions;
    check_case({"scene_check", reg.filename().string(), "regression input", dir, {"check", (dir / "scene.toml").string()}},
               tally);
  }
  const auto scenes = corpus_files("scenes");
  ASSERT_FALSE(scenes.empty());
  const int n = s.count(24);
  for (int k = 0; k < n; ++k) {
    const fs::path& seed = scenes[static_cast<std::size_t>(k) % scenes.size()];
    const Mutation m = mutator.text(read_file(seed));
    const fs::path dir = fresh_case_dir("scene_check_" + std::to_string(k));
    write_file(dir / "scene.toml", m.data);
    check_case({"scene_check", std::to_string(k), seed.filename().string() + ": " + m.description, dir,
                {"check", (dir / "scene.toml").string()}},
               tally);
  }
}

// Scene files to `cvd dem` itself: a tiny box runs in a fraction of a
// second; a mutation that asks for a long valid run is stopped (and counted).
TEST(Fuzz, SceneFilesToDem) {
  const Settings& s = settings();
  Tally tally{"scene -> cvd dem"};
  Mutator mutator(s.seed * 1000 + 2);
  const auto scenes = corpus_files("scenes");
  const int n = s.count(10);
  for (int k = 0; k < n; ++k) {
    const fs::path& seed = scenes[static_cast<std::size_t>(k) % scenes.size()];
    const Mutation m = mutator.text(read_file(seed));
    const fs::path dir = fresh_case_dir("scene_dem_" + std::to_string(k));
    write_file(dir / "scene.toml", m.data);
    Case c{"scene_dem", std::to_string(k), seed.filename().string() + ": " + m.description, dir,
           {"dem", (dir / "scene.toml").string(), "-o", (dir / "run").string(), "-j", "1"}};
    c.cpu_seconds = 2;
    c.may_time_out = true;
    check_case(c, tally);
  }
}

// A copy of the seed run's files `names` (relative to the run directory) in a
// fresh case directory.
fs::path copy_of_seed_run(const std::string& case_name, const std::vector<std::string>& names) {
  const fs::path dir = fresh_case_dir(case_name);
  for (const auto& name : names) {
    const fs::path from = seed_run() / name, to = dir / name;
    fs::create_directories(to.parent_path());
    fs::copy(from, to, fs::copy_options::recursive);
  }
  return dir;
}

// Regression inputs of `kind` laid over a copy of the seed run: each is a
// directory whose files replace those under the same names.
void replay_regressions(const std::string& kind, const std::vector<std::string>& names,
                        const std::function<std::vector<std::string>(const fs::path&)>& args, Tally& tally) {
  for (const auto& reg : regression_inputs(kind)) {
    const fs::path dir = copy_of_seed_run(kind + "_reg", names);
    for (const auto& e : fs::recursive_directory_iterator(reg)) {
      if (!e.is_regular_file()) continue;
      const fs::path to = dir / fs::relative(e.path(), reg);
      fs::create_directories(to.parent_path());
      fs::copy_file(e.path(), to, fs::copy_options::overwrite_existing);
    }
    ++tally.regressions;
    check_case({kind, reg.filename().string(), "regression input", dir, args(dir)}, tally);
  }
}

// The cases of one kind on a copy of the seed run: one of `targets` mutated
// (text or bytes), then the command.
void fuzz_run_files(const std::string& kind, int default_count, std::uint64_t stream,
                    const std::vector<std::string>& copied, const std::vector<std::string>& targets, bool binary,
                    const std::function<std::vector<std::string>(const fs::path&)>& args, Tally& tally,
                    double cpu_seconds = 30) {
  const Settings& s = settings();
  replay_regressions(kind, copied, args, tally);
  Mutator mutator(s.seed * 1000 + stream);
  const int n = s.count(default_count);
  for (int k = 0; k < n; ++k) {
    const std::string target = targets[mutator.rng().below(targets.size())];
    const fs::path dir = copy_of_seed_run(kind + "_" + std::to_string(k), copied);
    const std::string original = read_file(dir / target);
    const Mutation m = binary ? mutator.bytes(original, mutator.rng().chance(60)) : mutator.text(original);
    write_file(dir / target, m.data);
    Case c{kind, std::to_string(k), target + ": " + m.description, dir, args(dir)};
    c.cpu_seconds = cpu_seconds;
    check_case(c, tally);
  }
}

std::vector<std::string> cg_args(const fs::path& dir) { return {"cg", dir.string(), "--threads", "1"}; }
std::vector<std::string> compare_args(const fs::path& dir) { return {"compare", dir.string()}; }

// Snapshots (.snap) to `cvd cg` (which reads both) and `cvd compare` (the
// displacement of the slice).
TEST(Fuzz, SnapshotsToCgAndCompare) {
  Tally cg{"snapshot -> cvd cg"}, compare{"snapshot -> cvd compare"};
  const std::vector<std::string> snaps = {"dem/initial.snap", "dem/final.snap"};
  fuzz_run_files("snap_cg", 12, 3, {"scene.resolved.toml", "dem"}, snaps, true, cg_args, cg);
  fuzz_run_files("snap_compare", 6, 4, {"scene.resolved.toml", "dem", "cg", "fem"}, snaps, true, compare_args,
                 compare);
}

// Checkpoints: a killed run's DIR/.dem.partial/checkpoint.bin resumed by
// `cvd dem`, and another run's settled.bin started from (--settled-from).
TEST(Fuzz, CheckpointsToDem) {
  Tally resume{"checkpoint -> cvd dem (resume)"}, settled{"settled.bin -> cvd dem --settled-from"};
  auto resume_args = [](const fs::path& dir) {
    return std::vector<std::string>{"dem", (dir / "scene.toml").string(), "-o", (dir / "run").string(), "-j", "1"};
  };
  fuzz_run_files("checkpoint_resume", 10, 5, {"scene.toml", "run/.dem.partial"}, {"run/.dem.partial/checkpoint.bin"},
                 true, resume_args, resume);
  auto settled_args = [](const fs::path& dir) {
    return std::vector<std::string>{"dem",        (dir / "scene.toml").string(), "-o", (dir / "run").string(), "-j", "1",
                                    "--settled-from", (dir / "source").string()};
  };
  fuzz_run_files("settled_from", 6, 6, {"scene.toml", "source"}, {"source/dem/settled.bin"}, true,
                 settled_args, settled);
}

// LAMMPS dumps of a `cvd lammps` deck (the corpus's, of the seed scene) to `cvd cg`.
TEST(Fuzz, LammpsDumpsToCg) {
  Tally tally{"LAMMPS dump -> cvd cg"};
  std::vector<std::string> dumps;
  for (const char* stage : {"initial", "final"})
    for (const char* what : {"atoms", "pairs", "walls"}) dumps.push_back(std::string("lammps/") + stage + "_" + what + ".dump");
  auto args = [](const fs::path& dir) {
    return std::vector<std::string>{"cg", (dir / "lammps").string(), "--scene", (dir / "scene.toml").string(),
                                    "--threads", "1"};
  };
  fuzz_run_files("dump_cg", 12, 7, {"scene.toml", "lammps"}, dumps, false, args, tally);
}

// The stages' CSV, JSON and TOML files to `cvd cg`, `cvd compare` and `cvd report`.
TEST(Fuzz, StageFilesToCgCompareReport) {
  Tally cg{"scene.resolved.toml -> cvd cg"}, compare{"CSV/JSON/TOML -> cvd compare"},
      report{"CSV/JSON -> cvd report"};
  fuzz_run_files("resolved_cg", 6, 8, {"scene.resolved.toml", "dem"}, {"scene.resolved.toml"}, false, cg_args, cg);
  const std::vector<std::string> compare_inputs = {
      "scene.resolved.toml", "cg/base.csv",       "cg/base_force.csv", "cg/slice_y0.csv",
      "cg/slice_y0_displacement.csv", "fem/base.csv", "fem/base_traction.csv", "fem/slice_y0_displacement.csv",
      "fem/smoothed_base.csv", "fem/summary.json", "dem/summary.json", "cg/summary.json"};
  std::vector<std::string> present;
  for (const auto& f : compare_inputs)
    if (fs::exists(seed_run() / f)) present.push_back(f);
  fuzz_run_files("stage_compare", 20, 9, {"scene.resolved.toml", "dem", "cg", "fem"}, present, false, compare_args,
                 compare);
  std::vector<std::string> report_inputs;
  for (const auto& e : fs::directory_iterator(seed_run() / "compare"))
    if (e.path().extension() == ".json" || e.path().extension() == ".csv")
      report_inputs.push_back("compare/" + e.path().filename().string());
  std::sort(report_inputs.begin(), report_inputs.end());
  auto report_args = [](const fs::path& dir) { return std::vector<std::string>{"report", dir.string()}; };
  fuzz_run_files("stage_report", 3, 10, {"scene.resolved.toml", "dem", "cg", "fem", "compare"}, report_inputs, false,
                 report_args, report);
}

}  // namespace
}  // namespace cvd::fuzz
