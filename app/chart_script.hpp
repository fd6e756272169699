#pragma once
// The chart scripts `cvd report` and `cvd study` run with the configured
// python3 (compare/report.py, study_report.py, validity_report.py, embedded
// in the binary), each written into a directory of its own together with the
// reader package it imports (python/cvd_io, compare/python_package.hpp).
// Python puts the script's directory first on sys.path, so the copy beside
// the script is the one imported, from an installed binary as from the build.
#include <filesystem>
#include <string>

namespace cvd::app {

class ChartScript {
 public:
  // Creates DIR (replacing what a killed run left there) with DIR/NAME and
  // DIR/cvd_io/; throws RunFailure naming a file that cannot be written.
  ChartScript(const std::filesystem::path& dir, const std::string& name, const char* script);
  ~ChartScript();  // removes DIR
  ChartScript(const ChartScript&) = delete;
  ChartScript& operator=(const ChartScript&) = delete;

  // python3 DIR/NAME ARG1 ARG2, no shell, tied to cvd's life
  // (process/child_process.hpp); its wait status (0 when it succeeded).
  int run(const std::string& arg1, const std::string& arg2) const;

 private:
  std::filesystem::path dir_, script_;
};

}  // namespace cvd::app
