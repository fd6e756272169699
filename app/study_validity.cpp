// Lists of studies and the validity map (app/study_validity.hpp).
#include "app/study_validity.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <fstream>
#include <map>
#include <set>

#include "app/chart_script.hpp"
#include "app/compare_stages.hpp"
#include "app/errors.hpp"
#include "app/toml_section.hpp"
#include "common/json_path.hpp"
#include "compare/run_dir_io.hpp"
#include "compare/verdict.hpp"
#include "process/child_process.hpp"
#include "validity_script.hpp"

namespace cvd::app {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

toml::table parse_toml_file(const std::string& path) {
  try {
    return toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw SceneError(path, static_cast<int>(e.source().begin.line), "", std::string(e.description()));
  }
}

json read_json_file(const fs::path& path) {
  try {
    return compare::read_json(path.string());
  } catch (const compare::InputFileError& e) {
    throw UsageError(e.what());
  }
}

// One row of the map: a run of a study, from its compare/metrics.json. The
// DEM's numbers are those of study.json's (the plane's DEM source), the
// verdict the run's own object, copied as it is.
json validity_row(const std::string& stem, const json& study, const json& study_run, const fs::path& study_dir) {
  const std::string name = fs::path(study_run.at("dir").get<std::string>()).filename().string();
  const fs::path metrics_file = study_dir / name / "compare" / "metrics.json";
  const json m = read_json_file(metrics_file);
  const json dem = at_or_null(m, {"plane", "sources", "dem"});
  const json box = at_or_null(m, {"scene", "box"});
  const std::string plane = at_or_null(m, {"plane", "plane"}).is_string() ? m["plane"]["plane"].get<std::string>() : "base";
  return {
      {"study", stem},
      {"run", (fs::path(stem) / name).string()},
      {"scene", at_or_null(m, {"scene", "name"})},
      {"sweep", study.value("sweep", std::string())},
      {"value", at_or_null(study_run, {"value"})},
      {"box",
       {{"nx", at_or_null(box, {"nx"})},
        {"ny", at_or_null(box, {"ny"})},
        {"layers", at_or_null(box, {"layers"})},
        {"lx", at_or_null(box, {"lx"})},
        {"ly", at_or_null(box, {"ly"})}}},
      {"mu", at_or_null(m, {"scene", "mu"})},
      {"force", at_or_null(m, {"settings", "force"})},
      {"particles", at_or_null(m, {"scene", "particles"})},
      {"fb_over_applied", at_or_null(dem, {"fitted_force_over_applied"})},
      {"width_ratio", at_or_null(dem, {"width_ratio"})},
      {"width_ratio_formula", at_or_null(dem, {"width_ratio_formula"})},
      {"shape_class", at_or_null(dem, {"shape", "class"})},
      {"dip", at_or_null(dem, {"shape", "dip"})},
      {"four_fold_amplitude", at_or_null(dem, {"anisotropy", "amplitude"})},
      {"four_fold_threshold", at_or_null(m, {"settings", "four_fold_threshold"})},
      {"dem_route_reason", at_or_null(study_run, {"dem_route_reason"})},
      {"profile", (fs::path(stem) / name / "compare" / ("profile_" + plane + "_dem.csv")).string()},
      {"verdict", at_or_null(m, {"verdict"})},
  };
}

}  // namespace

std::optional<StudyList> read_study_list(const std::string& path) {
  if (!fs::is_regular_file(path)) throw UsageError(path + ": no such study file");
  const toml::table root = parse_toml_file(path);
  if (!root.contains("studies")) return std::nullopt;
  TomlSection top(path, &root, "", {"studies"});
  for (const char* key : {"scene", "sweep", "values", "forces"})
    if (top.has(key))
      top.fail(key, "give either studies (a list of study files) or scene with sweep + values or forces, not both");
  for (const auto& [key, node] : root)
    if (key.str() != "studies")
      top.fail(key.str(), "a list of studies holds only `studies`; set it in each listed study file");
  const toml::array* list = root["studies"].as_array();
  if (!list || list->empty()) top.fail("studies", "expected a non-empty list of study files");
  StudyList out{path, {}};
  std::set<std::string> stems;
  for (const toml::node& entry : *list) {
    const int line = entry.source().begin.line > 0 ? static_cast<int>(entry.source().begin.line) : top.line("studies");
    auto fail = [&](const std::string& what) { throw SceneError(path, line, "studies", what); };
    if (!entry.is_string()) fail("each entry must be a study file name (a string)");
    const std::string name = entry.value_or(std::string());
    const fs::path file = fs::path(path).parent_path() / name;
    if (!fs::is_regular_file(file)) fail(fmt::format("'{}' is not a file", file.string()));
    const std::string stem = file.stem().string();
    if (!stems.insert(stem).second)
      fail(fmt::format("'{}' listed twice or beside another study of the same name: each runs into DIR/{}",
                       name, stem));
    if (parse_toml_file(file.string()).contains("studies"))
      fail(fmt::format("'{}' lists studies itself: a list names study files of one sweep each, lists do not nest",
                       name));
    out.studies.push_back({file.string(), stem});
  }
  return out;
}

json validity_map(const fs::path& dir, const StudyList& list, const std::vector<FailedStudy>& failed) {
  json studies = json::array(), rows = json::array();
  for (const ListedStudy& listed : list.studies) {
    const fs::path study_dir = dir / listed.stem;
    const json study = read_json_file(study_dir / "study.json");
    try {
      json entry = {{"study", listed.stem},
                    {"file", listed.file},
                    {"scene", at_or_null(study, {"scene"})},
                    {"sweep", at_or_null(study, {"sweep"})},
                    {"route", at_or_null(study, {"route"})},
                    {"runs", study.at("runs").size()}};
      // A force sweep's linear regime, as its study.json gives it.
      for (const char* key : {"linear_regime", "tolerance", "definition"})
        if (study.contains(key)) entry[key] = study[key];
      studies.push_back(entry);
      for (const json& run : study.at("runs")) rows.push_back(validity_row(listed.stem, study, run, study_dir));
    } catch (const json::exception& e) {
      throw UsageError(fmt::format("{}: not a study of this version ({})", (study_dir / "study.json").string(), e.what()));
    }
  }
  // Runs per verdict class; runs without a verdict under "no verdict". The
  // name each continuum of the verdicts' misfits is reported by.
  json counts = json::object(), labels = json::object();
  for (const json& row : rows) {
    const json cls = at_or_null(row["verdict"], {"class"});
    const std::string key = cls.is_string() ? cls.get<std::string>() : "no verdict";
    counts[key] = counts.value(key, 0) + 1;
    const json misfits = at_or_null(row["verdict"], {"misfits"});
    if (misfits.is_object())
      for (auto it = misfits.begin(); it != misfits.end(); ++it) labels[it.key()] = compare::continuum_label(it.key());
  }
  json failed_studies = json::array();
  for (const FailedStudy& f : failed)
    failed_studies.push_back({{"study", f.study.stem}, {"file", f.study.file}, {"reason", f.reason}});
  return {{"list_file", list.file}, {"studies", studies},           {"rows", rows},
          {"counts", counts},       {"continuum_labels", labels}, {"failed_studies", failed_studies}};
}

std::string write_validity_map(const fs::path& dir, const StudyList& list, const std::vector<FailedStudy>& failed) {
  compare::write_text_atomically((dir / "validity.json").string(), validity_map(dir, list, failed).dump(2) + "\n");
  const fs::path page = dir / "validity.html";
  const int rc = ChartScript(dir / ".validity_report", "validity_report.py", compare::validity_script)
                     .run(dir.string(), page.string());
  if (rc != 0)
    throw RunFailure(fmt::format("study: the validity chart script failed ({})", process::describe_wait_status(rc)));
  return page.string();
}

}  // namespace cvd::app
