#pragma once
// The run-directory contract (docs/run_directory.md) shared by the stages:
// one writer at a time (an advisory lock), and a stage's results moved into
// place only when the stage succeeds.
#include <filesystem>
#include <string>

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

// A resolved scene's text without its leading comment lines (which name the
// file it came from): the same scene given by another path compares equal.
std::string scene_content(const std::string& resolved_toml);

}  // namespace cvd::app
