#include "app/chart_script.hpp"

#include <cerrno>
#include <fstream>
#include <system_error>

#include "app/errors.hpp"
#include "build_info.hpp"
#include "common/write_failure.hpp"
#include "process/child_process.hpp"
#include "python_package.hpp"

namespace cvd::app {
namespace fs = std::filesystem;

namespace {
void write_file(const fs::path& path, const char* text) {
  std::ofstream f(path);
  f << text;
  if (!f.flush()) throw RunFailure(write_failure(path.string(), errno));
}
}  // namespace

ChartScript::ChartScript(const fs::path& dir, const std::string& name, const char* script)
    : dir_(dir), script_(dir / name) {
  fs::remove_all(dir_);
  fs::create_directories(dir_ / "cvd_io");
  try {
    write_file(script_, script);
    for (const compare::PythonFile& f : compare::python_package) write_file(dir_ / f.path, f.text);
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
    throw;
  }
}

ChartScript::~ChartScript() {
  std::error_code ignored;
  fs::remove_all(dir_, ignored);
}

int ChartScript::run(const std::string& arg1, const std::string& arg2) const {
  try {
    return process::run_tied_child({build::python, script_.string(), arg1, arg2});
  } catch (const std::runtime_error& e) {
    throw RunFailure("report: " + std::string(e.what()));
  }
}

}  // namespace cvd::app
