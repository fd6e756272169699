// `cvd report DIR`: DIR/compare/metrics.json and the run's maps ->
// DIR/report.html, one self-contained page (charts by matplotlib, embedded
// as base64 PNGs; nothing is fetched when it is viewed).
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "app/command_registry.hpp"
#include "app/compare_stages.hpp"
#include "app/errors.hpp"
#include "build_info.hpp"
#include "compare/run_dir_io.hpp"
#include "compare/run_dir_reader.hpp"
#include "report_script.hpp"

namespace cvd::app {
namespace fs = std::filesystem;

namespace {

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

}  // namespace

int run_python(const std::string& script, const std::string& dir, const std::string& out) {
  const pid_t pid = fork();
  if (pid < 0) throw RunFailure("report: cannot start " + std::string(build::python));
  if (pid == 0) {
    const char* argv[] = {build::python, script.c_str(), dir.c_str(), out.c_str(), nullptr};
    execv(build::python, const_cast<char* const*>(argv));
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

std::string run_report_stage(const std::string& dir_arg) {
  const fs::path dir(dir_arg);
  if (!fs::is_directory(dir)) throw UsageError(dir_arg + ": not a directory");
  validate_inputs(dir);
  const fs::path script = dir / "compare" / ".report.py";
  {
    std::ofstream f(script);
    f << compare::report_script;
    if (!f) throw RunFailure("report: cannot write " + script.string());
  }
  const fs::path out = dir / "report.html";
  const int rc = run_python(script.string(), dir.string(), out.string());
  fs::remove(script);
  if (rc != 0) {
    fs::remove(out.string() + ".tmp");
    throw RunFailure(fmt::format("report: the chart script failed (exit {}; {} with matplotlib)", rc, build::python));
  }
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
