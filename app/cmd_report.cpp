// `cvd report DIR`: DIR/compare/metrics.json and the run's maps ->
// DIR/report.html, one self-contained page (charts by matplotlib, embedded
// as base64 PNGs; nothing is fetched when it is viewed). With
// DIR/bench/routes_vs_dynamics.csv it adds the section "Static routes:
// accuracy against time".
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <algorithm>
#include <fstream>
#include <vector>

#include "app/chart_script.hpp"
#include "app/command_registry.hpp"
#include "app/compare_stages.hpp"
#include "app/errors.hpp"
#include "app/run_directory.hpp"
#include "common/write_failure.hpp"
#include "build_info.hpp"
#include "compare/run_dir_io.hpp"
#include "compare/run_dir_reader.hpp"
#include "process/child_process.hpp"
#include "report_script.hpp"

namespace cvd::app {
namespace fs = std::filesystem;

namespace {

// The chart script's exit status when it could not write the page (it has
// said why, naming the file: compare/report.py).
constexpr int write_failure_status = 3;

// Whether the file system holding DIR has no space left: a chart script
// that failed there was most likely stopped by the full disk (matplotlib
// writes caches too), not by the charts.
bool disk_full(const fs::path& dir) {
  struct statvfs s {};
  return ::statvfs(dir.c_str(), &s) == 0 && s.f_bavail == 0;
}

// Every input the page draws must exist and parse before the script runs,
// so that a bad run directory gets a message naming the file and no page.
void validate_inputs(const fs::path& dir) {
  const fs::path metrics_path = dir / "compare" / "metrics.json";
  if (!fs::exists(metrics_path))
    throw UsageError(metrics_path.string() + ": missing (run `cvd compare " + dir.string() + "` first)");
  try {
    const nlohmann::json m = compare::read_json(metrics_path.string());
    if (!m.is_object() || !m.contains("files") || !m.contains("plane") || !m["plane"].contains("plane"))
      throw compare::InputFileError(metrics_path.string() + ": not a cvd metrics file (no 'files' or 'plane')");
    for (auto it = m["files"].begin(); it != m["files"].end(); ++it) {
      const auto& f = it.value();
      compare::read_table((dir / f.at("path").get<std::string>()).string(),
                          f.at("columns").get<std::vector<std::string>>());
    }
    const std::string plane = m["plane"]["plane"].get<std::string>();
    compare::read_table((dir / "cg" / (plane + ".csv")).string(), compare::stress_columns);
    compare::read_table((dir / "cg" / "base_force.csv").string(), {"x", "y", "f_z"});
    for (const std::string& v : compare::fem_variants) {
      if (!fs::is_directory(dir / v)) continue;
      compare::read_table((dir / v / (plane + ".csv")).string(), compare::stress_columns);
      compare::read_table_one_of((dir / v / "base_traction.csv").string(), compare::base_traction_headers);
      compare::read_table((dir / v / "slice_y0_displacement.csv").string(), compare::displacement_columns);
    }
    for (const char* stage : {"cg", "fem", "fem_lattice"})
      for (const char* side : {"side_xlo", "side_xhi", "side_ylo", "side_yhi"}) {
        const fs::path p = dir / stage / (std::string(side) + ".csv");
        if (fs::exists(p)) compare::read_table(p.string(), compare::stress_columns);
      }
    const fs::path du = dir / "cg" / "slice_y0_displacement.csv";
    if (fs::exists(du)) compare::read_table(du.string(), compare::displacement_columns);
  } catch (const compare::InputFileError& e) {
    throw UsageError(e.what());
  } catch (const nlohmann::json::exception& e) {
    throw UsageError(fmt::format("{}: unexpected content ({})", metrics_path.string(), e.what()));
  }
}

// DIR/bench/routes_vs_dynamics.csv, when there is one (the static routes'
// accuracy against time, bench/static/routes_vs_dynamics.py -o DIR/bench):
// the columns the report's section reads, and numbers where it needs them.
void validate_routes_csv(const fs::path& path) {
  if (!fs::exists(path)) return;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  // Cells of one CSV line; a quoted cell (methods) may hold commas and "" for a quote.
  const auto split = [](const std::string& text) {
    std::vector<std::string> cells(1);
    bool quoted = false;
    for (std::size_t i = 0; i < text.size(); ++i) {
      const char ch = text[i];
      if (ch == '"' && quoted && i + 1 < text.size() && text[i + 1] == '"') {
        cells.back() += '"';
        ++i;
      } else if (ch == '"') {
        quoted = !quoted;
      } else if (ch == ',' && !quoted) {
        cells.emplace_back();
      } else if (ch != '\r') {
        cells.back() += ch;
      }
    }
    return cells;
  };
  const std::vector<std::string> header = split(line);
  const std::vector<std::string> numeric = {"n", "mu", "force", "settle_s", "response_s", "l2_misfit"};
  std::vector<long> columns;
  for (const std::string& name : numeric) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw UsageError(fmt::format("{}:1: no column '{}'", path.string(), name));
    columns.push_back(it - header.begin());
  }
  for (const char* name : {"route", "settle_route", "fell_back"})
    if (std::find(header.begin(), header.end(), name) == header.end())
      throw UsageError(fmt::format("{}:1: no column '{}'", path.string(), name));
  // The misfits against the quasi-static reference: optional (older CSVs
  // have none), numbers when there (nan where a force has no such reference).
  std::vector<std::string> names = numeric;
  for (const char* name : {"l2_vs_quasistatic", "max_vs_quasistatic"}) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) continue;
    columns.push_back(it - header.begin());
    names.emplace_back(name);
  }
  for (long row = 2; std::getline(in, line); ++row) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = split(line);
    for (std::size_t k = 0; k < columns.size(); ++k) {
      const long c = columns[k];
      char* end = nullptr;
      const std::string cell = c < static_cast<long>(cells.size()) ? cells[c] : "";
      std::strtod(cell.c_str(), &end);
      if (cell.empty() || *end != '\0')
        throw UsageError(fmt::format("{}:{}: '{}' is not a number ({})", path.string(), row, cell, names[k]));
    }
  }
}

}  // namespace

std::string run_report_stage(const std::string& dir_arg) {
  const fs::path dir(dir_arg);
  if (!fs::is_directory(dir)) throw UsageError(dir_arg + ": not a directory");
  const RunDirectoryLock lock(dir);
  const fs::path scene_path = dir / "scene.resolved.toml";
  if (!fs::exists(scene_path)) throw UsageError(scene_path.string() + ": missing (not a run directory?)");
  check_stage_files(dir, parse_scene_file(scene_path.string()), true);
  validate_inputs(dir);
  validate_routes_csv(dir / "bench" / "routes_vs_dynamics.csv");
  // The script and the page in DIR/.report.partial (removed however the
  // stage ends); the page is renamed to DIR/report.html when complete.
  const StageDirectory stage(dir, "report");
  const fs::path page = stage.path() / "report.html";
  const ChartScript script(stage.path() / "script", "report.py", compare::report_script);
  const int status = script.run(dir.string(), page.string());
  const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (rc == write_failure_status)
    throw RunFailure("report: " + (dir / "report.html").string() + " was not written (see above)");
  if (rc != 0 && disk_full(dir))
    throw RunFailure(write_failure((dir / "report.html").string(), ENOSPC));
  if (rc != 0)
    throw RunFailure(fmt::format("report: the chart script failed ({}; {} with matplotlib)",
                                 process::describe_wait_status(status), build::python));
  const fs::path out = dir / "report.html";
  fs::rename(page, out);
  return out.string();
}

namespace {
bool registered = register_command(
    {"report", "Write DIR/report.html: one self-contained page with the comparison's charts", 60,
     [](CLI::App& sub) -> std::function<int()> {
       auto dir = std::make_shared<std::string>();
       sub.add_option("dir", *dir, "Run directory with compare/metrics.json")->required();
       return [dir] {
         fmt::print("{}\n", run_report_stage(*dir));
         return 0;
       };
     }});
}  // namespace

}  // namespace cvd::app
