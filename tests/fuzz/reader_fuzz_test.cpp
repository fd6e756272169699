// The readers fuzzed in-process, many cases a second (no cvd start-up): the
// scene parser, the snapshot, checkpoint and LAMMPS dump readers, and the
// stage tables and JSON files of compare/. Each mutated input must either be
// read or be refused with the reader's own error (the one the command line
// turns into exit 2) naming the file; any other exception (std::bad_alloc,
// std::length_error, a JSON type error) or a crash is a failure. A scene
// that parses must also resolve to a TOML that parses back to itself
// (docs/scenes.md: scene.resolved.toml parses back to the same settings),
// and its derived numbers and work estimate must be computable.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <iostream>
#include <string>

#include "app/budget.hpp"
#include "app/errors.hpp"
#include "app/scene.hpp"
#include "compare/run_dir_io.hpp"
#include "dem/checkpoint.hpp"
#include "dem/derived.hpp"
#include "dem/lammps_dump.hpp"
#include "dem/snapshot_io.hpp"
#include "tests/fuzz/fuzz_support.hpp"
#include "tests/fuzz/mutator.hpp"

namespace cvd::fuzz {
namespace {

namespace fs = std::filesystem;

struct ReaderTally {
  std::string kind;
  int cases = 0, read = 0, refused = 0, failures = 0;
  ~ReaderTally() {
    std::cout << "fuzz: " << kind << " (in-process): " << cases << " cases: " << read << " read, " << refused
              << " refused; " << failures << " failures" << std::endl;
  }
};

// Runs `read` on the case; `Refusal` is the reader's own error type. The
// failing input is kept under the work directory for the corpus.
template <typename Refusal>
void read_case(ReaderTally& tally, const std::string& name, const std::string& description, const fs::path& named,
               const std::function<void()>& read) {
  ++tally.cases;
  std::string problem;
  try {
    read();
    ++tally.read;
    return;
  } catch (const Refusal& e) {
    ++tally.refused;
    if (std::string(e.what()).find(named.string()) != std::string::npos) return;
    problem = std::string("refused without naming ") + named.string() + ": " + e.what();
  } catch (const std::exception& e) {
    problem = std::string("threw ") + typeid(e).name() + ": " + e.what();
  }
  ++tally.failures;
  const fs::path kept = work_root() / "failures" / (tally.kind + "_" + name);
  fs::create_directories(kept.parent_path());
  std::error_code ec;
  fs::copy(named.parent_path(), kept, fs::copy_options::recursive, ec);
  ADD_FAILURE() << tally.kind << " case " << name << " (" << description << "): " << problem << "\n  kept in "
                << kept.string();
}

TEST(FuzzReaders, SceneParser) {
  const Settings& s = settings();
  ReaderTally tally{"scene parser"};
  Mutator mutator(s.seed * 1000 + 101);
  std::vector<fs::path> seeds = corpus_files("scenes");
  ASSERT_FALSE(seeds.empty());
  // Parsed, resolved, parsed back, derived and estimated; UsageError is the
  // other exit-2 error of a scene and must name the file too.
  auto parse = [](const fs::path& path) {
    try {
      const app::Scene scene = app::parse_scene_file(path.string());
      const std::string resolved = app::resolved_scene_toml(scene);
      const app::Scene again = app::parse_scene_string(resolved, path.string());
      if (app::resolved_scene_toml(again) != resolved)
        throw std::logic_error("the resolved scene does not parse back to itself:\n" + resolved);
      dem::derive(scene.dem);
      app::estimate_stages(scene);
    } catch (const app::UsageError& e) {
      throw app::SceneError(std::string(e.what()).find(path.string()) != std::string::npos ? path.string() : "",
                            0, "", e.what());
    }
  };
  const fs::path dir = fresh_case_dir("parse");
  const fs::path path = dir / "scene.toml";
  for (const auto& reg : regression_inputs("scene_check")) {
    fs::copy_file(reg, path, fs::copy_options::overwrite_existing);
    read_case<app::SceneError>(tally, reg.filename().string(), "regression input", path, [&] { parse(path); });
  }
  for (int k = 0; k < s.count(3000); ++k) {
    const fs::path& seed = seeds[static_cast<std::size_t>(k) % seeds.size()];
    const Mutation m = mutator.text(read_file(seed));
    write_file(path, m.data);
    read_case<app::SceneError>(tally, std::to_string(k), seed.filename().string() + ": " + m.description, path,
                               [&] { parse(path); });
  }
}

// Binary state files: `count` byte mutations of the seed run's `file`
// (60 % with the checksum resealed, so that the structure checks are reached).
template <typename Refusal>
void fuzz_binary(const std::string& kind, const std::string& file, int count, std::uint64_t stream,
                 const std::function<void(const std::string&)>& read) {
  const Settings& s = settings();
  ReaderTally tally{kind};
  Mutator mutator(s.seed * 1000 + stream);
  const std::string original = read_file(seed_run() / file);
  ASSERT_GT(original.size(), 16u) << file;
  const fs::path dir = fresh_case_dir(kind);
  const fs::path path = dir / fs::path(file).filename();
  for (int k = 0; k < s.count(count); ++k) {
    const Mutation m = mutator.bytes(original, mutator.rng().chance(60));
    write_file(path, m.data);
    read_case<Refusal>(tally, std::to_string(k), m.description, path, [&] { read(path.string()); });
  }
}

TEST(FuzzReaders, Snapshots) {
  fuzz_binary<dem::SnapshotReadError>("snapshot reader", "dem/final.snap", 2000, 102,
                                      [](const std::string& p) { dem::read_snapshot(p); });
}

TEST(FuzzReaders, Checkpoints) {
  fuzz_binary<dem::CheckpointReadError>("checkpoint reader", "source/dem/settled.bin", 2000, 103,
                                        [](const std::string& p) { dem::read_checkpoint(p); });
}

TEST(FuzzReaders, LammpsDumps) {
  const Settings& s = settings();
  ReaderTally tally{"LAMMPS dump reader"};
  Mutator mutator(s.seed * 1000 + 104);
  const fs::path dir = fresh_case_dir("dumps");
  const char* files[] = {"final_atoms.dump", "final_pairs.dump", "final_walls.dump"};
  for (int k = 0; k < s.count(600); ++k) {
    for (const char* f : files) fs::copy_file(seed_run() / "lammps" / f, dir / f, fs::copy_options::overwrite_existing);
    const char* target = files[mutator.rng().below(3)];
    const Mutation m = mutator.text(read_file(dir / target));
    write_file(dir / target, m.data);
    read_case<dem::DumpError>(tally, std::to_string(k), std::string(target) + ": " + m.description, dir / target,
                              [&] { dem::read_lammps_stage(dir.string(), "final"); });
  }
}

TEST(FuzzReaders, StageTablesAndJson) {
  const Settings& s = settings();
  ReaderTally tables{"stage table reader"}, json{"stage JSON reader"};
  Mutator mutator(s.seed * 1000 + 105);
  const fs::path dir = fresh_case_dir("tables");
  struct Input {
    const char* file;
    std::function<void(const std::string&)> read;
  };
  const std::vector<Input> inputs = {
      {"cg/base.csv", [](const std::string& p) { compare::read_table(p, compare::stress_columns); }},
      {"cg/base_force.csv", [](const std::string& p) { compare::read_table(p, {"x", "y", "f_z"}); }},
      {"fem/base_traction.csv",
       [](const std::string& p) { compare::read_table_one_of(p, compare::base_traction_headers); }},
      {"fem/slice_y0_displacement.csv",
       [](const std::string& p) {
         compare::displacements(compare::read_table(p, compare::displacement_columns));
       }},
      {"cg/slice_y0.csv",
       [](const std::string& p) {
         double z = 0;
         compare::stress_map(compare::read_table(p, compare::stress_columns), "s_zz", &z);
       }}};
  for (int k = 0; k < s.count(1500); ++k) {
    const Input& in = inputs[mutator.rng().below(inputs.size())];
    const fs::path path = dir / fs::path(in.file).filename();
    const Mutation m = mutator.text(read_file(seed_run() / in.file));
    write_file(path, m.data);
    read_case<compare::InputFileError>(tables, std::to_string(k), std::string(in.file) + ": " + m.description, path,
                                       [&] { in.read(path.string()); });
  }
  const char* json_files[] = {"compare/metrics.json", "fem/summary.json", "dem/summary.json"};
  for (int k = 0; k < s.count(600); ++k) {
    const char* f = json_files[mutator.rng().below(3)];
    const fs::path path = dir / fs::path(f).filename();
    const Mutation m = mutator.text(read_file(seed_run() / f));
    write_file(path, m.data);
    read_case<compare::InputFileError>(json, std::to_string(k), std::string(f) + ": " + m.description, path,
                                       [&] { compare::read_json(path.string()); });
  }
}

}  // namespace
}  // namespace cvd::fuzz
