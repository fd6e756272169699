#pragma once
// `cvd dem` from the static suite: a fresh directory with the scene written
// into it, the command run through run_command (tests/support), and what the
// run directory holds.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "dem/snapshot_io.hpp"
#include "tests/support/test_support.hpp"

namespace cvd::static_tests {

namespace fs = std::filesystem;

// A fresh directory under the temporary one, holding scene.toml = `toml`
// (named after the process too: ctest -j runs a suite's tests side by side).
inline fs::path scene_dir(const std::string& name, const std::string& toml) {
  const fs::path dir = fs::temp_directory_path() / ("cvd_static_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  testing_support::write_file(dir / "scene.toml", toml);
  return dir;
}

// `cvd dem DIR/scene.toml -o DIR/RUN EXTRA`.
inline testing_support::CommandResult run_dem(const fs::path& dir, const std::string& run,
                                              const std::string& extra = "") {
  return testing_support::run_command("'" CVD_BINARY "' dem '" + (dir / "scene.toml").string() + "' -o '" +
                                      (dir / run).string() + "' " + extra);
}

inline nlohmann::json read_summary(const fs::path& run) {
  nlohmann::json j;
  std::ifstream(run / "dem" / "summary.json") >> j;
  return j;
}

// The extra upward force the walls put on the packing, final - initial [mg].
inline double wall_load(const fs::path& run) {
  const dem::Snapshot a = dem::read_snapshot((run / "dem" / "initial.snap").string());
  const dem::Snapshot b = dem::read_snapshot((run / "dem" / "final.snap").string());
  double dz = 0;
  for (const auto& w : b.wall_contacts) dz += w.force[2];
  for (const auto& w : a.wall_contacts) dz -= w.force[2];
  return dz;
}

// Runs of scenes that differ only in how the state was reached compare
// their snapshots' states (the scene hash cleared), not their headers.
using testing_support::snapshot_state;

}  // namespace cvd::static_tests
