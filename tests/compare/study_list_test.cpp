// `cvd study` over a list of studies (`studies = [...]`) on tiny scenes (72
// and 128 particles, no FEM): each listed study runs into DIR/<stem> as it
// would on its own, DIR/validity.json holds one row per run whose numbers
// and verdict are the run's own compare/metrics.json ones (read back here
// with nlohmann, not through cvd's records), the page has its charts, a
// rerun keeps every run, and bad lists exit 2 naming the file, the line and
// the key, with nothing written.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "common/json_path.hpp"
#include "tests/support/test_support.hpp"

namespace {
namespace fs = std::filesystem;
using nlohmann::json;
constexpr auto& run = cvd::testing_support::run_command;
constexpr auto& slurp = cvd::testing_support::read_file;
using cvd::at_or_null;

// The shared tiny scene (one DEM thread) without its FEM.
const std::string tiny_scene = std::string(cvd::testing_support::tiny_scene) + "[fem]\nenabled = false\n";
// Two tiny studies: a box.n sweep (the sizes kind) and a force sweep, both
// on the linear route, which stays inside its regime at these forces on
// this box (tests/compare/study_test.cpp).
const char* sizes_study = "scene = \"tiny.toml\"\nsweep = \"box.n\"\nvalues = [3, 4]\nroute = \"linear\"\n";
const char* forces_study = "scene = \"tiny.toml\"\nforces = [0.05, 0.1]\nroute = \"linear\"\n";
const char* two_studies = "studies = [\"sizes.toml\", \"forces.toml\"]\n";

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

class StudyList : public ::testing::Test {
 protected:
  void SetUp() override {
    work_ = fs::temp_directory_path() / ("cvd_study_list_test_" + std::to_string(getpid()) + "_" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(work_);
    fs::create_directories(work_);
    write("tiny.toml", tiny_scene);
    write("sizes.toml", sizes_study);
    write("forces.toml", forces_study);
  }
  void TearDown() override { fs::remove_all(work_); }
  void write(const std::string& name, const std::string& text) { std::ofstream(work_ / name) << text; }
  cvd::testing_support::CommandResult study(const std::string& file, const std::string& args) {
    return run("cd " + work_.string() + " && timeout 600 " + std::string(CVD_BINARY) + " study " + file + " " + args);
  }
  fs::path work_;
};

// Every run of both studies is a row; each row's numbers are those of the
// run's compare/metrics.json (the DEM source of its plane, its scene and
// settings), its verdict that file's object as it is (null where it has
// none); the counts per class add up to the runs; each study's directory
// holds the study.json a study of its own writes, and the force sweep's
// linear regime is copied from it.
TEST_F(StudyList, ValidityRowsAreEachRunsOwnMetricsAndVerdict) {
  write("list.toml", two_studies);
  const fs::path out = work_ / "out";
  const auto r = study("list.toml", "-o " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find((out / "validity.html").string()), std::string::npos) << r.output;
  for (const char* page : {"sizes/study.html", "forces/study.html"}) EXPECT_TRUE(fs::is_regular_file(out / page));
  const json v = json::parse(slurp(out / "validity.json"));
  ASSERT_EQ(v["studies"].size(), 2u);
  EXPECT_EQ(v["studies"][0]["study"], "sizes");
  EXPECT_EQ(v["studies"][1]["study"], "forces");
  const json forces = json::parse(slurp(out / "forces" / "study.json"));
  EXPECT_EQ(v["studies"][1]["linear_regime"], forces["linear_regime"]);
  EXPECT_FALSE(v["studies"][0].contains("linear_regime"));  // only a force sweep has one

  const std::vector<std::string> expected_runs = {"sizes/box_n_3", "sizes/box_n_4", "forces/force_0.05",
                                                  "forces/force_0.1"};
  ASSERT_EQ(v["rows"].size(), expected_runs.size());
  std::map<std::string, int> classes;
  bool any_verdict = false;
  for (std::size_t k = 0; k < expected_runs.size(); ++k) {
    const json& row = v["rows"][k];
    SCOPED_TRACE(expected_runs[k]);
    EXPECT_EQ(row["run"], expected_runs[k]);
    const fs::path run_dir = out / expected_runs[k];
    const json m = json::parse(slurp(run_dir / "compare" / "metrics.json"));
    const json& dem = m["plane"]["sources"]["dem"];
    EXPECT_DOUBLE_EQ(row["fb_over_applied"].get<double>(), dem["fitted_force_over_applied"].get<double>());
    EXPECT_EQ(row["width_ratio"], at_or_null(dem, {"width_ratio"}));
    EXPECT_EQ(row["width_ratio_formula"], at_or_null(dem, {"width_ratio_formula"}));
    EXPECT_EQ(row["shape_class"], dem["shape"]["class"]);
    EXPECT_DOUBLE_EQ(row["dip"].get<double>(), dem["shape"]["dip"].get<double>());
    EXPECT_EQ(row["four_fold_amplitude"], at_or_null(dem, {"anisotropy", "amplitude"}));
    EXPECT_EQ(row["verdict"], at_or_null(m, {"verdict"}));
    EXPECT_DOUBLE_EQ(row["mu"].get<double>(), m["scene"]["mu"].get<double>());
    EXPECT_DOUBLE_EQ(row["force"].get<double>(), m["settings"]["force"].get<double>());
    EXPECT_DOUBLE_EQ(row["box"]["lx"].get<double>(), m["scene"]["box"]["lx"].get<double>());
    EXPECT_EQ(row["box"]["layers"], 4);
    // The particles against another file: the DEM stage's own count.
    EXPECT_EQ(row["particles"], json::parse(slurp(run_dir / "dem" / "summary.json"))["particles"]);
    EXPECT_TRUE(fs::is_regular_file(out / row["profile"].get<std::string>()));
    const json cls = at_or_null(m, {"verdict", "class"});
    ++classes[cls.is_string() ? cls.get<std::string>() : "no verdict"];
    any_verdict = any_verdict || !at_or_null(m, {"verdict"}).is_null();
  }
  // The swept values reach the runs: box.n 3 and 4, forces 0.05 and 0.1.
  EXPECT_EQ(v["rows"][0]["box"]["nx"], 3);
  EXPECT_EQ(v["rows"][1]["box"]["nx"], 4);
  EXPECT_DOUBLE_EQ(v["rows"][2]["force"].get<double>(), 0.05);
  EXPECT_DOUBLE_EQ(v["rows"][3]["force"].get<double>(), 0.1);
  EXPECT_EQ(v["rows"][0]["sweep"], "box.n");
  EXPECT_EQ(v["rows"][2]["sweep"], "load.force");
  std::map<std::string, int> counted;
  for (auto it = v["counts"].begin(); it != v["counts"].end(); ++it) counted[it.key()] = it.value().get<int>();
  EXPECT_EQ(counted, classes);

  EXPECT_TRUE(any_verdict);  // every comparison records one (compare/verdict.hpp)
  for (const json& row : v["rows"])
    for (auto it = row["verdict"]["misfits"].begin(); it != row["verdict"]["misfits"].end(); ++it)
      EXPECT_TRUE(v["continuum_labels"][it.key()].is_string()) << it.key();

  // The page: the verdict table first, then the charts of the data there is.
  // A box.n and a force sweep with verdicts: the misfits against L, F_B/F_app
  // against F, the shape class against the side and the verdict map; no
  // friction sweep, and the page says so.
  const std::string page = slurp(out / "validity.html");
  EXPECT_EQ(page.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_LT(page.find("<h2>Verdicts</h2>"), page.find("data:image/png;base64,"));
  EXPECT_EQ(count(page, "data:image/png;base64,"), 4u);
  EXPECT_NE(page.find("No friction sweep"), std::string::npos);
  for (const json& row : v["rows"])
    EXPECT_NE(page.find(row["verdict"]["text"].get<std::string>()), std::string::npos) << row["run"];
  EXPECT_FALSE(fs::exists(out / ".validity_report"));  // the script and its package
}

// The same run once: a friction sweep whose mu = 1 run is the sizes sweep's
// n = 3 run (the scene's own mu is 1; the resolved scenes are equal) is not
// run again. --dry-run counts it as reused; the run makes it hard links to
// the first run's files (the same inodes, so the same bytes), its study.json
// row says which run it reuses, and the validity map has a row for it; a
// rerun keeps it like any other run.
TEST_F(StudyList, ARunOfTheSameSceneInAnotherStudyIsReusedNotRunAgain) {
  write("friction.toml", "scene = \"tiny.toml\"\nsweep = \"contact.mu\"\nvalues = [0.5, 1.0]\nroute = \"linear\"\n");
  write("list.toml", "studies = [\"sizes.toml\", \"friction.toml\"]\n");
  const fs::path out = work_ / "out";
  const auto dry = study("list.toml", "--dry-run -o " + out.string());
  ASSERT_EQ(dry.status, 0) << dry.output;
  EXPECT_NE(dry.output.find("contact_mu_1 (reused: the same scene as " + (out / "sizes" / "box_n_3").string() + ")"),
            std::string::npos)
      << dry.output;
  EXPECT_EQ(count(dry.output, "(reused: "), 1u) << dry.output;
  EXPECT_NE(dry.output.find("studies: 2 studies, 4 runs (0 kept, 1 reused)"), std::string::npos) << dry.output;
  EXPECT_FALSE(fs::exists(out));

  const auto r = study("list.toml", "-o " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(count(r.output, "(reused: the same scene as"), 1u) << r.output;
  EXPECT_EQ(count(r.output, "(runs: "), 3u) << r.output;
  const fs::path first = out / "sizes" / "box_n_3", reused = out / "friction" / "contact_mu_1";
  for (const char* file : {"scene.resolved.toml", "dem/final.snap", "cg/base.csv", "compare/metrics.json"}) {
    SCOPED_TRACE(file);
    EXPECT_TRUE(fs::equivalent(first / file, reused / file));
    EXPECT_GE(fs::hard_link_count(reused / file), 2u);
  }
  // The other friction run is a run of its own (mu = 0.5).
  EXPECT_FALSE(fs::equivalent(out / "friction" / "contact_mu_0.5" / "dem" / "final.snap", first / "dem" / "final.snap"));
  const json friction = json::parse(slurp(out / "friction" / "study.json"));
  ASSERT_EQ(friction["runs"].size(), 2u);
  EXPECT_FALSE(friction["runs"][0].contains("reused_from"));
  EXPECT_EQ(friction["runs"][1]["reused_from"], first.string());
  const json sizes = json::parse(slurp(out / "sizes" / "study.json"));
  EXPECT_EQ(friction["runs"][1]["metrics"], sizes["runs"][0]["metrics"]);
  const json v = json::parse(slurp(out / "validity.json"));
  ASSERT_EQ(v["rows"].size(), 4u);
  EXPECT_EQ(v["rows"][3]["run"], "friction/contact_mu_1");
  EXPECT_EQ(v["rows"][3]["verdict"], v["rows"][0]["verdict"]);

  const auto again = study("list.toml", "-o " + out.string());
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_EQ(count(again.output, "(kept: same scene"), 4u) << again.output;
}

// A listed study whose run fails (here a DEM stage given too few steps to
// come to rest) is named and left out, and the others still run: exit 1
// naming it, the map holds the other study's runs and names the failed one
// (in validity.json and at the top of the page), and the failed study
// leaves no study.json.
TEST_F(StudyList, AFailedStudyIsNamedAndTheOthersStillRun) {
  write("stuck.toml", "name = \"stuck\"\n[box]\nn = 3\nlayers = 4\n[dem]\nmax_steps = 50\nthreads = 1\n"
                      "[fem]\nenabled = false\n");
  write("stuck_sizes.toml", "scene = \"stuck.toml\"\nsweep = \"box.n\"\nvalues = [3, 4]\n");
  write("list.toml", "studies = [\"stuck_sizes.toml\", \"sizes.toml\"]\n");
  const fs::path out = work_ / "out";
  const auto r = study("list.toml", "-o " + out.string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("stuck_sizes.toml failed: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("not at rest after dem.max_steps = 50 steps"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1 of 2 studies failed"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "stuck_sizes" / "study.json"));
  EXPECT_TRUE(fs::is_regular_file(out / "sizes" / "study.json"));
  const json v = json::parse(slurp(out / "validity.json"));
  ASSERT_EQ(v["studies"].size(), 1u);
  EXPECT_EQ(v["studies"][0]["study"], "sizes");
  ASSERT_EQ(v["rows"].size(), 2u);
  for (const json& row : v["rows"]) EXPECT_EQ(row["run"].get<std::string>().rfind("sizes/", 0), 0u) << row["run"];
  ASSERT_EQ(v["failed_studies"].size(), 1u);
  EXPECT_EQ(v["failed_studies"][0]["study"], "stuck_sizes");
  EXPECT_EQ(v["failed_studies"][0]["reason"], "run box_n_3: the dem stage failed (exit 1)");
  const std::string page = slurp(out / "validity.html");
  EXPECT_LT(page.find("Not in this map: "), page.find("<h2>Verdicts</h2>"));
}

// --dry-run of a list gives each study's runs under DIR/<stem> and their sum;
// after the list has run, it finds every run kept, and a rerun keeps every
// run (their metrics.json untouched) and writes the same rows again; a kept
// run without a verdict gets a null one.
TEST_F(StudyList, DryRunSumsTheStudiesAndARerunKeepsEveryRun) {
  write("list.toml", two_studies);
  const fs::path out = work_ / "out";
  const auto dry = study("list.toml", "--dry-run -o " + out.string());
  ASSERT_EQ(dry.status, 0) << dry.output;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_NE(dry.output.find((out / "sizes" / "box_n_4").string()), std::string::npos) << dry.output;
  EXPECT_NE(dry.output.find((out / "forces" / "force_0.1").string()), std::string::npos) << dry.output;
  EXPECT_EQ(count(dry.output, "2 runs (0 kept)"), 2u) << dry.output;
  // The list's total is the studies' totals plus its own page.
  std::smatch m;
  double per_study = 0;
  const std::regex study_total(R"(study: 2 runs \(0 kept\), estimated ([0-9.e+]+) s)");
  for (auto it = std::sregex_iterator(dry.output.begin(), dry.output.end(), study_total);
       it != std::sregex_iterator(); ++it)
    per_study += std::stod((*it)[1]);
  ASSERT_TRUE(std::regex_search(dry.output, m,
                                std::regex(R"(studies: 2 studies, 4 runs \(0 kept\), estimated ([0-9.e+]+) s)")))
      << dry.output;
  EXPECT_GT(std::stod(m[1]), per_study * 0.99);  // each printed to 3 digits

  ASSERT_EQ(study("list.toml", "-o " + out.string()).status, 0);
  const json first = json::parse(slurp(out / "validity.json"));
  std::map<std::string, fs::file_time_type> written;
  for (const json& row : first["rows"]) {
    const fs::path metrics = out / row["run"].get<std::string>() / "compare" / "metrics.json";
    written[metrics.string()] = fs::last_write_time(metrics);
  }
  const auto dry_again = study("list.toml", "--dry-run -o " + out.string());
  ASSERT_EQ(dry_again.status, 0) << dry_again.output;
  EXPECT_NE(dry_again.output.find("studies: 2 studies, 4 runs (4 kept)"), std::string::npos) << dry_again.output;
  const auto again = study("list.toml", "-o " + out.string());
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_EQ(count(again.output, "(kept: same scene"), 4u) << again.output;
  EXPECT_EQ(count(again.output, "(runs: "), 0u) << again.output;
  for (const auto& [metrics, time] : written) EXPECT_EQ(fs::last_write_time(metrics), time) << metrics;
  EXPECT_EQ(json::parse(slurp(out / "validity.json"))["rows"], first["rows"]);

  // A run whose metrics.json records no verdict (made before there was one)
  // is kept; its row's verdict is null, counted and shown as such.
  const fs::path no_verdict = out / "sizes" / "box_n_4" / "compare" / "metrics.json";
  json metrics = json::parse(slurp(no_verdict));
  ASSERT_TRUE(metrics.contains("verdict"));
  metrics.erase("verdict");
  std::ofstream(no_verdict) << metrics.dump();
  const auto without = study("list.toml", "-o " + out.string());
  ASSERT_EQ(without.status, 0) << without.output;
  EXPECT_EQ(count(without.output, "(kept: same scene"), 4u) << without.output;
  const json v = json::parse(slurp(out / "validity.json"));
  EXPECT_TRUE(v["rows"][1]["verdict"].is_null());
  EXPECT_FALSE(v["rows"][0]["verdict"].is_null());
  EXPECT_EQ(v["counts"]["no verdict"], 1);
  EXPECT_NE(slurp(out / "validity.html").find("no verdict recorded"), std::string::npos);
}

TEST_F(StudyList, BadListsExitTwoNamingFileLineAndKeyAndWriteNothing) {
  write("nested.toml", "studies = [\"sizes.toml\"]\n");
  write("bad_sweep.toml", "scene = \"tiny.toml\"\nsweep = \"box.nn\"\nvalues = [3, 4]\n");
  const fs::path out = work_ / "out";
  for (auto [text, expect] : {
           // A listed file that is not there, named at its own line of the list.
           std::pair{"studies = [\n  \"sizes.toml\",\n  \"missing.toml\",\n]\n", "list.toml:3: key 'studies': '"},
           // Lists do not nest.
           std::pair{"studies = [\"sizes.toml\", \"nested.toml\"]\n", "list.toml:1: key 'studies': 'nested.toml' lists"},
           // A list is not a study of one sweep too.
           std::pair{"studies = [\"sizes.toml\"]\nsweep = \"box.n\"\n", "list.toml:2: key 'sweep'"},
           std::pair{"studies = [\"sizes.toml\"]\nscene = \"tiny.toml\"\n", "list.toml:2: key 'scene'"},
           std::pair{"studies = [\"sizes.toml\"]\ntolerance = 0.1\n", "list.toml:2: key 'tolerance'"},
           std::pair{"studies = []\n", "list.toml:1: key 'studies'"},
           std::pair{"studies = \"sizes.toml\"\n", "list.toml:1: key 'studies'"},
           std::pair{"studies = [\"sizes.toml\", 3]\n", "list.toml:1: key 'studies'"},
           std::pair{"studies = [\"sizes.toml\", \"sizes.toml\"]\n", "list.toml:1: key 'studies': 'sizes.toml' listed twice"},
           // A listed study's own error names its own file, line and key,
           // before any listed study runs.
           std::pair{"studies = [\"sizes.toml\", \"bad_sweep.toml\"]\n", "bad_sweep.toml:2: key 'sweep'"}}) {
    SCOPED_TRACE(text);
    write("list.toml", text);
    const auto r = study("list.toml", "-o " + out.string());
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find(expect), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out));
  }
  // The cluster export takes one sweep at a time.
  write("list.toml", two_studies);
  const auto r = study("list.toml", "--lammps " + out.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--lammps and --collect take a study of one sweep"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

// scenes/studies/reference.toml lists every row of the reference study: each
// other study file there but the demo's and the other lists.
TEST_F(StudyList, ReferenceListNamesEveryShippedStudyButTheDemo) {
  const fs::path dir = fs::path(CVD_SOURCE_DIR) / "scenes" / "studies";
  std::set<std::string> shipped, listed;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().extension() == ".toml" && entry.path().stem() != "demo_forces" &&
        slurp(entry.path()).find("\nstudies = [") == std::string::npos)
      shipped.insert(entry.path().filename().string());
  // The study files a list names.
  const auto entries = [&dir](const char* list) {
    const std::string text = slurp(dir / list);
    const std::regex entry(R"re("([A-Za-z0-9_]+\.toml)")re");
    std::set<std::string> names;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), entry); it != std::sregex_iterator(); ++it)
      names.insert((*it)[1]);
    return names;
  };
  listed = entries("reference.toml");
  EXPECT_EQ(listed, shipped);
  const fs::path out = work_ / "dry";
  const auto r = run(std::string(CVD_BINARY) + " study " + (dir / "reference.toml").string() + " --dry-run -o " +
                     out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("studies: " + std::to_string(shipped.size()) + " studies"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  // reference_lattice.toml: the same rows but the seed ensembles (disorder).
  std::set<std::string> without_seeds;
  for (const auto& name : listed)
    if (slurp(dir / name).find("\nseeds = ") == std::string::npos) without_seeds.insert(name);
  EXPECT_EQ(entries("reference_lattice.toml"), without_seeds);
}

}  // namespace
