#pragma once
// Shared by the test suites (library cvd_test_support): running a command,
// reading and writing files, what a directory holds, the numeric CSV tables
// the stages write, a snapshot's state, and the tiny scene the end-to-end
// tests run.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace cvd::testing_support {

struct CommandResult {
  int status;          // exit status, -1 when the command did not exit normally
  std::string output;  // stdout and stderr together
};

// Runs `cmd` through the shell and collects its output and exit status.
CommandResult run_command(const std::string& cmd);

// The file's bytes ("" when it cannot be read).
std::string read_file(const std::filesystem::path& p);

// Writes `text` to `p` (its directory made first, an earlier file replaced);
// returns p, for the command lines that name it.
std::string write_file(const std::filesystem::path& p, const std::string& text);

// Every regular file under `dir` with its bytes, by its path relative to dir.
std::map<std::string, std::string> directory_contents(const std::filesystem::path& dir);

// Rows of a comma-separated table of numbers after its header line.
std::vector<std::vector<double>> read_numeric_csv(const std::filesystem::path& p, std::string* header = nullptr);

// A snapshot file's bytes with its scene hash cleared: the state itself, bit
// for bit, for runs of scenes that differ only in how the state was reached
// (another route, another run's settle, another value of a sweep), whose
// headers record other hashes.
std::string snapshot_state(const std::filesystem::path& snap);

// A 72-particle box (3 x 3 lattice constants, 4 layers) with tight rest
// tolerances on two threads, ending in its [cg] section (spacing 0.25),
// which a test may extend before adding sections of its own.
extern const char* const tiny_scene;

}  // namespace cvd::testing_support
