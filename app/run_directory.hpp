#pragma once
// The run-directory contract (docs/run_directory.md) shared by the stages:
// one writer at a time (an advisory lock), and a stage's results moved into
// place only when the stage succeeds.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <string>

#include "app/scene.hpp"

namespace cvd::app {

// flock(2) on DIR/.cvd.lock, held for the object's life. A second process
// writing the same directory is refused with UsageError (exit 2). Stages
// started by `cvd run` run under their parent's lock (the environment
// variable CVD_LOCKED_RUN_DIR names the directory it holds).
class RunDirectoryLock {
 public:
  explicit RunDirectoryLock(const std::filesystem::path& dir);
  ~RunDirectoryLock();
  RunDirectoryLock(const RunDirectoryLock&) = delete;
  RunDirectoryLock& operator=(const RunDirectoryLock&) = delete;
  // Marks the lock as held for the child processes this one starts.
  void hand_to_children() const;

 private:
  int fd_ = -1;
  std::string dir_;
};

// DIR/.NAME.partial: where the stage NAME writes while it runs.
std::filesystem::path partial_stage_directory(const std::filesystem::path& dir, const std::string& name);
// Moves DIR/.NAME.partial to DIR/NAME, replacing a previous DIR/NAME whole.
void commit_stage_directory(const std::filesystem::path& dir, const std::string& name);
// Moves FROM to TO, replacing a previous TO whole (TO.old on the way).
void replace_directory(const std::filesystem::path& from, const std::filesystem::path& to);

// DIR/.NAME.partial for the life of a stage that does not resume (cg, fem,
// compare, report): created empty, renamed to DIR/NAME by commit(), removed
// when the stage ends without committing (it failed or was refused).
class StageDirectory {
 public:
  StageDirectory(const std::filesystem::path& dir, const std::string& name);
  ~StageDirectory();
  StageDirectory(const StageDirectory&) = delete;
  StageDirectory& operator=(const StageDirectory&) = delete;
  const std::filesystem::path& path() const { return partial_; }
  void commit();

 private:
  std::filesystem::path dir_, partial_;
  std::string name_;
  bool committed_ = false;
};

// Which scene a stage file belongs to. Every stage file records the content
// hash of the scene it was made for (app/scene.hpp scene_hash). Refuses
// FILE with UsageError (exit 2) when the hash it records is not `scene`'s,
// naming FILE and the scene it belongs to (DIR/scene.resolved.toml when
// that is the one). A file recording none (0: made by an older version)
// passes.
void check_scene_of(const std::filesystem::path& file, std::uint64_t recorded, const Scene& scene,
                    const std::filesystem::path& dir);
// The hash a stage summary records under "scene_hash"; 0 when it has none.
std::uint64_t recorded_scene_hash(const nlohmann::json& summary, const std::filesystem::path& file);
// check_scene_of for every stage summary present in DIR: dem/summary.json,
// cg/summary.json, fem/summary.json, fit/summary.json, compare/metrics.json (with
// `with_metrics`), and the FEM variants fem_lattice/ and fem_fitted/,
// which belong to the scene of their own scene.resolved.toml: that scene
// must be `scene` but for the material.
void check_stage_files(const std::filesystem::path& dir, const Scene& scene, bool with_metrics);

}  // namespace cvd::app
