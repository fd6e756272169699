#pragma once
// The comparison and report stages as functions, so that `cvd run` and
// `cvd demo` call the same code as `cvd compare DIR` and `cvd report DIR`.
#include <map>
#include <string>

namespace cvd::app {

// Stage wall times measured by the caller (cvd run), seconds by stage name;
// they take precedence over the stage summaries' own figures.
using StageTimes = std::map<std::string, double>;

// Reads DIR (scene.resolved.toml, cg/, fem*/), writes DIR/compare/.
// Throws UsageError naming a missing or corrupt file (nothing written then).
void run_compare_stage(const std::string& dir, const StageTimes& times = {});

// Reads DIR/compare/metrics.json and the tables it lists, writes DIR/report.html;
// returns its path. UsageError for missing/corrupt inputs, RunFailure if the
// chart script fails.
std::string run_report_stage(const std::string& dir);

}  // namespace cvd::app
