#include "tests/support/test_support.hpp"

#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>

#include "dem/snapshot_io.hpp"

namespace cvd::testing_support {

namespace fs = std::filesystem;

CommandResult run_command(const std::string& cmd) {
  CommandResult r{-1, ""};
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (std::size_t n = fread(buf, 1, sizeof buf, p)) r.output.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

std::string write_file(const fs::path& p, const std::string& text) {
  if (p.has_parent_path()) fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary | std::ios::trunc) << text;
  return p.string();
}

std::map<std::string, std::string> directory_contents(const fs::path& dir) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) m[fs::relative(e.path(), dir).string()] = read_file(e.path());
  return m;
}

std::vector<std::vector<double>> read_numeric_csv(const fs::path& p, std::string* header) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  if (header) *header = line;
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

// Read (so that a damaged file is refused) and written again with hash 0 by
// the snapshot code itself, which alone knows the layout.
std::string snapshot_state(const fs::path& snap) {
  const fs::path copy = snap.string() + ".state";
  dem::write_snapshot(copy.string(), dem::read_snapshot(snap.string()), 0);
  std::string bytes = read_file(copy);
  fs::remove(copy);
  return bytes;
}

// One DEM thread: a 72-particle step is a few microseconds of work, and
// with tests running side by side on every core a second thread waits at
// each step's barriers for a descheduled partner (a study of two such runs
// then takes minutes instead of seconds).
const char* const tiny_scene =
    "name = \"tiny\"\n"
    "[box]\nn = 3\nlayers = 4\n"
    "[dem]\nsettle_ke_tol = 1e-10\nrelax_ke_tol = 1e-12\nforce_tol = 1e-4\nthreads = 1\n"
    "[cg]\nspacing = 0.25\n";

}  // namespace cvd::testing_support
