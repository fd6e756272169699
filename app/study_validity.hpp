#pragma once
// A study file that lists study files (docs/scenes.md, "Lists of studies"),
// and the validity map over their runs (docs/comparison.md, "The validity
// map"): DIR/validity.json, one row per run of every listed study (box,
// friction, force, the DEM's F_B/F_app, width ratio, shape class, dip and
// four-fold amplitude, and the run's verdict as its compare/metrics.json
// holds it), and DIR/validity.html drawn from it by compare/validity_report.py.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace cvd::app {

// One entry of `studies`: the study file (the list's directory joined to the
// entry) and the name of its directory in the list's output, DIR/<stem>.
struct ListedStudy {
  std::string file;
  std::string stem;
};

struct StudyList {
  std::string file;
  std::vector<ListedStudy> studies;
};

// The list in `path`, or nothing when the file has no top-level `studies`
// key (it is a study of one sweep). A bad list throws SceneError naming the
// file, the line and the key: `studies` not a non-empty list of strings, a
// listed file missing or listed twice, two listed files of the same stem, a
// listed file that lists studies itself (lists do not nest), `studies`
// beside any other key. A listed file that is no TOML throws its own
// SceneError; its study keys are the caller's to check (parse_study).
// UsageError when `path` is not a file.
std::optional<StudyList> read_study_list(const std::string& path);

// A listed study that failed, and why: the map names it and leaves it out.
struct FailedStudy {
  ListedStudy study;
  std::string reason;
};

// validity.json's content from DIR/<stem>/study.json and each run's
// compare/metrics.json (docs/comparison.md, "The validity map") for the
// studies of `list`, and `failed_studies` for those in `failed`. UsageError
// naming a missing or unreadable file.
nlohmann::json validity_map(const std::filesystem::path& dir, const StudyList& list,
                            const std::vector<FailedStudy>& failed = {});

// Writes DIR/validity.json and DIR/validity.html; returns the page's path.
// RunFailure when the chart script fails.
std::string write_validity_map(const std::filesystem::path& dir, const StudyList& list,
                               const std::vector<FailedStudy>& failed = {});

}  // namespace cvd::app
