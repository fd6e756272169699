// `cvd study` on a tiny scene (72 particles, no FEM): the force sweep's
// runs, its linear regime and its page; bad study files exit 2 naming the
// file, line and key, with nothing written.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "tests/support/test_support.hpp"

namespace {
namespace fs = std::filesystem;
using nlohmann::json;
constexpr auto& run = cvd::testing_support::run_command;
using cvd::testing_support::read_file;

const std::string tiny_scene = std::string(cvd::testing_support::tiny_scene) + "[fem]\nenabled = false\n";

class Study : public ::testing::Test {
 protected:
  void SetUp() override {
    work_ = fs::temp_directory_path() / ("cvd_study_test_" + std::to_string(getpid()) + "_" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(work_);
    fs::create_directories(work_);
    std::ofstream(work_ / "tiny.toml") << tiny_scene;
  }
  void TearDown() override { fs::remove_all(work_); }
  cvd::testing_support::CommandResult study(const std::string& text, const fs::path& out) {
    std::ofstream(work_ / "study.toml") << text;
    return run("cd " + work_.string() + " && timeout 600 " + std::string(CVD_BINARY) + " study study.toml -o " +
               out.string());
  }
  fs::path work_;
};

// On the linear route, inside its regime, the response is one linear solve of
// the contact network, so F_B/F_app is the same at every force (to the hold's
// rest tolerance) and the linear regime spans the whole sweep. This 72-particle
// box leaves that regime near 1 mg (the active set does not settle and the
// route falls back to dynamics), so the forces stay below it and the test
// checks that no run fell back.
TEST_F(Study, LinearRouteSweepIsLinearAndItsRegimeSpansEveryForce) {
  const fs::path out = work_ / "out";
  const auto r = study("scene = \"tiny.toml\"\nforces = [0.2, 0.05, 0.1]\nroute = \"linear\"\n", out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find((out / "study.html").string()), std::string::npos);
  const json s = json::parse(read_file(out / "study.json"));
  ASSERT_EQ(s["runs"].size(), 3u);
  EXPECT_EQ(s["route"], "linear");
  double lo = 1e300, hi = 0;
  for (const json& run_entry : s["runs"]) {
    const fs::path dir = run_entry["dir"].get<std::string>();
    const fs::path run_dir = dir.is_absolute() ? dir : work_ / dir;
    // Each run is the scene at its own force, compared on its own.
    const json m = json::parse(read_file(run_dir / "compare" / "metrics.json"));
    EXPECT_DOUBLE_EQ(m["settings"]["force"].get<double>(), run_entry["force"].get<double>());
    EXPECT_DOUBLE_EQ(run_entry["dem"].get<double>(),
                     m["plane"]["sources"]["dem"]["fitted_force_over_applied"].get<double>());
    EXPECT_FALSE(fs::exists(run_dir / "report.html"));  // one page for the study
    EXPECT_EQ(run_entry["dem_route_reason"], "");
    const json dem = json::parse(read_file(run_dir / "dem" / "summary.json"));
    EXPECT_EQ(dem["route"], "linear");
    EXPECT_FALSE(dem.contains("route_reason")) << "fell back: " << dem["route_reason"];
    EXPECT_EQ(dem["linear_response"]["active_set"]["solves"], 1);
    lo = std::min(lo, run_entry["dem"].get<double>()), hi = std::max(hi, run_entry["dem"].get<double>());
  }
  EXPECT_GT(lo, 0.5);
  EXPECT_LT(hi / lo - 1, 1e-5);
  // One settle for the sweep: the first run (the smallest force; the study
  // runs them in order) keeps its settled state and the others start from
  // it, so all three start from the same bits.
  const fs::path first = out / "force_0.05";
  EXPECT_TRUE(fs::exists(first / "dem" / "settled.bin"));
  for (const char* later : {"force_0.1", "force_0.2"}) {
    const json dem = json::parse(read_file(out / later / "dem" / "summary.json"));
    EXPECT_EQ(fs::path(dem["settled_from"].get<std::string>()), fs::absolute(first).lexically_normal()) << later;
    // Each run of a sweep is its own scene: the states compare without the headers' hashes.
    EXPECT_EQ(cvd::testing_support::snapshot_state(out / later / "dem" / "initial.snap"),
              cvd::testing_support::snapshot_state(first / "dem" / "initial.snap"))
        << later;
  }
  const json& lin = s["linear_regime"]["dem"];
  EXPECT_EQ(lin["runs"], 3);
  EXPECT_DOUBLE_EQ(lin["force_lo"].get<double>(), 0.05);
  EXPECT_DOUBLE_EQ(lin["force_hi"].get<double>(), 0.2);
  const std::string page = read_file(out / "study.html");
  EXPECT_EQ(page.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(page.find("data:image/png;base64,"), std::string::npos);
  EXPECT_FALSE(fs::exists(out / ".study_report"));  // the script and its package
}

// Damped dynamics at 50 mg on a 72-particle box (its weight is 72 mg) is
// far outside the linear response: the regime ends before it (measured
// F_B/F_app 0.945, 0.953 at 0.5 and 1 mg, 1.10 at 50 mg).
TEST_F(Study, DynamicsSweepEndsItsLinearRegimeBeforeALargeForce) {
  const fs::path out = work_ / "out";
  const auto r = study("scene = \"tiny.toml\"\nforces = [0.5, 1, 50]\n", out);
  ASSERT_EQ(r.status, 0) << r.output;
  const json s = json::parse(read_file(out / "study.json"));
  const json& lin = s["linear_regime"]["dem"];
  EXPECT_DOUBLE_EQ(lin["force_lo"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(lin["force_hi"].get<double>(), 1.0);
  EXPECT_GT(s["runs"][2]["dem"].get<double>() / lin["mean_ratio"].get<double>(), 1.05);
}

// A friction sweep (sweep = "contact.mu"): each run is the scene with its own
// mu (its resolved scene says so), the study's per-run metrics are the run's
// own metrics.json numbers, and the page has the metric charts and the scaled
// profiles. Measured on this 72-particle box: mu = 0 gives a two-peak base
// profile (dip 0.50), mu = 1 a one-peak one.
TEST_F(Study, FrictionSweepCollectsEachRunsMetricsAndItsScaledProfile) {
  const fs::path out = work_ / "out";
  const auto r = study("scene = \"tiny.toml\"\nsweep = \"contact.mu\"\nvalues = [0.0, 1.0]\nroute = \"linear\"\n", out);
  ASSERT_EQ(r.status, 0) << r.output;
  const json s = json::parse(read_file(out / "study.json"));
  EXPECT_EQ(s["sweep"], "contact.mu");
  ASSERT_EQ(s["runs"].size(), 2u);
  EXPECT_FALSE(s.contains("linear_regime"));  // only a force sweep has one
  for (std::size_t k = 0; k < 2; ++k) {
    const json& run_entry = s["runs"][k];
    const double mu = run_entry["value"].get<double>();
    EXPECT_DOUBLE_EQ(mu, k == 0 ? 0.0 : 1.0);
    const fs::path dir = run_entry["dir"].get<std::string>();
    const fs::path run_dir = dir.is_absolute() ? dir : work_ / dir;
    EXPECT_EQ(run_dir.filename().string(), k == 0 ? "contact_mu_0" : "contact_mu_1");
    const std::string resolved = read_file(run_dir / "scene.resolved.toml");
    const std::size_t contact = resolved.find("[contact]");
    ASSERT_NE(contact, std::string::npos);
    const std::size_t mu_at = resolved.find("\nmu = ", contact);
    ASSERT_NE(mu_at, std::string::npos);
    EXPECT_DOUBLE_EQ(std::stod(resolved.substr(mu_at + 6)), mu);
    const json m = json::parse(read_file(run_dir / "compare" / "metrics.json"))["plane"]["sources"]["dem"];
    const json& got = run_entry["metrics"]["dem"];
    EXPECT_DOUBLE_EQ(got["fitted_force_over_applied"].get<double>(), m["fitted_force_over_applied"].get<double>());
    EXPECT_DOUBLE_EQ(got["fwhm"].get<double>(), m["fwhm"].get<double>());
    EXPECT_EQ(got["shape_class"], m["shape"]["class"]);
    EXPECT_DOUBLE_EQ(got["dip"].get<double>(), m["shape"]["dip"].get<double>());
    EXPECT_DOUBLE_EQ(got["misfit"]["boussinesq_cg"]["relative_l2"].get<double>(),
                     m["misfit"]["boussinesq_cg"]["relative_l2"].get<double>());
    EXPECT_TRUE(fs::is_regular_file(out / run_entry["profile"].get<std::string>()));
    // Each run's verdict, as its own metrics.json holds it (no FEM: the analytic continua alone).
    const json verdict = json::parse(read_file(run_dir / "compare" / "metrics.json"))["verdict"];
    EXPECT_EQ(run_entry["verdict"], verdict);
    EXPECT_TRUE(verdict["misfits"].contains("boussinesq")) << verdict;
  }
  EXPECT_EQ(s["runs"][0]["metrics"]["dem"]["shape_class"], "two-peak");
  EXPECT_EQ(s["runs"][1]["metrics"]["dem"]["shape_class"], "one-peak");
  const std::string page = read_file(out / "study.html");
  EXPECT_NE(page.find("metrics against contact.mu"), std::string::npos);
  EXPECT_NE(page.find("DEM profiles scaled by their maximum"), std::string::npos);
  EXPECT_NE(page.find(s["runs"][1]["verdict"]["text"].get<std::string>()), std::string::npos);
  std::size_t images = 0;
  for (std::size_t at = page.find("data:image/png;base64,"); at != std::string::npos;
       at = page.find("data:image/png;base64,", at + 1))
    ++images;
  EXPECT_EQ(images, 2u);
}

// The shipped studies (scenes/studies/, one per row of docs/model.md §8's
// reference study) all pass the scene parser for every value; --dry-run lists
// the runs and writes nothing.
TEST_F(Study, ShippedStudiesAreValidForEveryValue) {
  int files = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(CVD_SOURCE_DIR) / "scenes" / "studies")) {
    if (entry.path().extension() != ".toml") continue;
    ++files;
    SCOPED_TRACE(entry.path().string());
    const fs::path out = work_ / "dry";
    const auto r = run(std::string(CVD_BINARY) + " study " + entry.path().string() + " --dry-run -o " + out.string());
    EXPECT_EQ(r.status, 0) << r.output;
    std::size_t runs = 0;
    for (std::size_t at = r.output.find("study: "); at != std::string::npos; at = r.output.find("study: ", at + 1))
      ++runs;
    EXPECT_GE(runs, 2u) << r.output;
    EXPECT_FALSE(fs::exists(out));
  }
  EXPECT_GE(files, 8);
}

// --dry-run counts the runs a real study makes, and the particles of each
// that its estimate (app/study_cost.hpp) is built on, as the real study then
// finds them: the runs in study.json and the particles each run's DEM stage
// built. The estimate's seconds are a model of this CPU class's throughput;
// how close they come is measured in bench/compare, not asserted here (a
// shared machine's wall time is no test). study.json holds each run's
// seconds per stage (its metrics.json record) and their sums over the study.
TEST_F(Study, DryRunCountsTheRunsAndTheParticlesTheStudyMakes) {
  const fs::path out = work_ / "out";
  std::ofstream(work_ / "study.toml") << "scene = \"tiny.toml\"\nsweep = \"contact.mu\"\nvalues = [0.0, 1.0]\n";
  const auto dry = run("cd " + work_.string() + " && " + std::string(CVD_BINARY) + " study study.toml --dry-run -o " +
                       out.string());
  ASSERT_EQ(dry.status, 0) << dry.output;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_NE(dry.output.find("an estimate, not a measurement"), std::string::npos) << dry.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(dry.output, m, std::regex(R"(study: (\d+) runs \(0 kept\), estimated ([0-9.e+]+) s)")))
      << dry.output;
  const std::size_t counted = std::stoul(m[1]);
  EXPECT_GT(std::stod(m[2]), 0.0);
  // Each run's line: its particles and an estimate whose stages add up.
  std::vector<long> particles;
  const std::regex run_line(
      R"(\((\d+) particles, \w+, estimated ([0-9.e+]+) s: dem ([0-9.e+]+), cg ([0-9.e+]+), fem ([0-9.e+]+), other ([0-9.e+]+)\))");
  for (auto it = std::sregex_iterator(dry.output.begin(), dry.output.end(), run_line); it != std::sregex_iterator();
       ++it) {
    particles.push_back(std::stol((*it)[1]));
    double stages = 0;
    for (int k = 3; k <= 6; ++k) stages += std::stod((*it)[k]);
    EXPECT_NEAR(stages, std::stod((*it)[2]), 0.01 * stages) << it->str();  // printed to 3 digits
  }
  ASSERT_EQ(particles.size(), counted) << dry.output;
  const auto r = study("scene = \"tiny.toml\"\nsweep = \"contact.mu\"\nvalues = [0.0, 1.0]\n", out);
  ASSERT_EQ(r.status, 0) << r.output;
  const json s = json::parse(read_file(out / "study.json"));
  EXPECT_EQ(counted, s["runs"].size());
  EXPECT_EQ(counted, 2u);
  std::map<std::string, double> sums;
  std::size_t index = 0;
  for (const json& run_entry : s["runs"]) {
    const fs::path run_dir = out / fs::path(run_entry["dir"].get<std::string>()).filename();
    const json dem = json::parse(read_file(run_dir / "dem" / "summary.json"));
    EXPECT_EQ(dem["particles"].get<long>(), particles.at(index++));
    for (const char* stage : {"dem", "cg", "compare"}) {
      ASSERT_TRUE(run_entry["seconds"].contains(stage)) << run_entry["seconds"];
      sums[stage] += run_entry["seconds"][stage].get<double>();
    }
    // The DEM stage's wall time includes its own measured loop.
    EXPECT_GE(run_entry["seconds"]["dem"].get<double>(), dem["wall_time_s"].get<double>());
  }
  for (const auto& [stage, sum] : sums) EXPECT_NEAR(s["seconds"][stage].get<double>(), sum, 1e-9 * sum) << stage;
}

// A study rerun with the same command keeps every complete run of the same
// scene and cvd version and reruns the rest: a run whose recorded version is
// changed reruns (its metrics.json is rewritten with this version), the other
// is left untouched; a run whose resolved scene is changed is listed to run
// again by --dry-run.
TEST_F(Study, RerunKeepsMatchingRunsAndRerunsOnlyTheChangedOne) {
  const fs::path out = work_ / "out";
  const std::string text = "scene = \"tiny.toml\"\nsweep = \"contact.mu\"\nvalues = [0.0, 1.0]\n";
  ASSERT_EQ(study(text, out).status, 0);
  const fs::path kept = out / "contact_mu_0", changed = out / "contact_mu_1";
  json m = json::parse(read_file(changed / "compare" / "metrics.json"));
  const std::string version = m["versions"]["cvd"];
  m["versions"]["cvd"] = "0.0.0-other";
  std::ofstream(changed / "compare" / "metrics.json") << m.dump();
  const auto kept_time = fs::last_write_time(kept / "compare" / "metrics.json");
  const auto kept_dem = fs::last_write_time(kept / "dem" / "final.snap");
  const auto changed_dem = fs::last_write_time(changed / "dem" / "final.snap");
  const auto r = study(text, out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("contact_mu_0 (kept: same scene"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("contact_mu_1 (runs: made by cvd 0.0.0-other"), std::string::npos) << r.output;
  EXPECT_EQ(fs::last_write_time(kept / "compare" / "metrics.json"), kept_time);
  EXPECT_EQ(fs::last_write_time(kept / "dem" / "final.snap"), kept_dem);
  EXPECT_NE(fs::last_write_time(changed / "dem" / "final.snap"), changed_dem);  // the DEM ran again
  EXPECT_EQ(json::parse(read_file(changed / "compare" / "metrics.json"))["versions"]["cvd"], version);
  EXPECT_EQ(json::parse(read_file(out / "study.json"))["runs"].size(), 2u);

  // Another scene in a run directory: that run alone is to run again.
  std::string scene = read_file(kept / "scene.resolved.toml");
  const std::size_t at = scene.find("\nmu = ", scene.find("[contact]"));
  ASSERT_NE(at, std::string::npos);
  scene.replace(at, 7, "\nmu = 0.5\n# was: ");
  std::ofstream(kept / "scene.resolved.toml") << scene;
  const auto dry = run("cd " + work_.string() + " && " + std::string(CVD_BINARY) + " study study.toml --dry-run -o " +
                       out.string());
  ASSERT_EQ(dry.status, 0) << dry.output;
  EXPECT_NE(dry.output.find("contact_mu_1 (kept: same scene"), std::string::npos) << dry.output;
  EXPECT_EQ(dry.output.find("contact_mu_0 (kept"), std::string::npos) << dry.output;
  EXPECT_NE(dry.output.find("2 runs (1 kept)"), std::string::npos) << dry.output;
}

// A run's FEM stage that its study scaled from another run (summary.json
// `scaled_from`, by `factor`) against an independent fresh `cvd fem` solve
// of that run's own scene (the main material's, or the variant's scene as
// its directory records it) into FRESH: every number of every table the
// stage writes agrees to the solver's tolerance, and the supports'
// reactions carry the run's own force. Returns the tables compared.
int expect_scaled_stage_is_a_fresh_solve(const fs::path& run_dir, const std::string& stage, const std::string& from,
                                         double factor, const fs::path& fresh) {
  SCOPED_TRACE(run_dir.string() + " " + stage);
  const json summary = json::parse(read_file(run_dir / stage / "summary.json"));
  EXPECT_TRUE(summary.contains("scaled_from")) << summary.dump(2);
  if (!summary.contains("scaled_from")) return 0;
  EXPECT_EQ(summary["scaled_from"]["run"], from);
  EXPECT_NEAR(summary["scaled_from"]["factor"].get<double>(), factor, 1e-12 * factor);
  const double force = summary["load"]["force"].get<double>();
  EXPECT_NEAR(summary["total_reaction_force"][2].get<double>(), force, 1e-9 * force);
  const fs::path scene = stage == "fem" ? run_dir / "scene.resolved.toml" : run_dir / stage / "scene.resolved.toml";
  const auto solve = run(std::string(CVD_BINARY) + " fem " + scene.string() + " -o " + fresh.string());
  EXPECT_EQ(solve.status, 0) << solve.output;
  const json fresh_summary = json::parse(read_file(fresh / "fem" / "summary.json"));
  EXPECT_EQ(summary["scene_hash"], fresh_summary["scene_hash"]);  // the run's own scene
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(summary["total_reaction_force"][k].get<double>(),
                fresh_summary["total_reaction_force"][k].get<double>(), 1e-9 * force);
  int compared = 0;
  for (const auto& entry : fs::directory_iterator(fresh / "fem")) {
    if (entry.path().extension() != ".csv") continue;
    const fs::path name = entry.path().filename();
    SCOPED_TRACE(name.string());
    std::string header_scaled, header_fresh;
    const auto a = cvd::testing_support::read_numeric_csv(run_dir / stage / name, &header_scaled);
    const auto b = cvd::testing_support::read_numeric_csv(entry.path(), &header_fresh);
    EXPECT_EQ(header_scaled, header_fresh);
    EXPECT_EQ(a.size(), b.size());
    if (a.size() != b.size() || b.empty()) continue;
    // The coordinates as they are; every other column's largest
    // difference against the table's largest value (a column that is zero
    // by symmetry holds round-off only). A solve is exact to its relative
    // residual (fem.tolerance, 1e-10; this box's is direct).
    const std::size_t coordinates = header_fresh.rfind("x,y,z,", 0) == 0 ? 3 : 2;
    double scale = 0;
    for (const auto& row : b)
      for (std::size_t c = coordinates; c < row.size(); ++c) scale = std::max(scale, std::abs(row[c]));
    EXPECT_GT(scale, 0.0);
    for (std::size_t c = 0; c < b.front().size(); ++c) {
      double diff = 0;
      for (std::size_t row = 0; row < b.size(); ++row) diff = std::max(diff, std::abs(a[row][c] - b[row][c]));
      EXPECT_LE(diff, c < coordinates ? 0.0 : 1e-8 * scale) << "column " << c;
    }
    ++compared;
  }
  return compared;
}

// The FEM is linear in the force (docs/fem.md "Reuse across runs"): a
// force sweep solves its FEM stages in its first run and scales them into
// the others, each then the same as a fresh solve at its own force.
TEST_F(Study, ForceSweepScalesTheFirstRunsFemAndAFreshSolveAgrees) {
  std::ofstream(work_ / "fem.toml") << cvd::testing_support::tiny_scene << "[fem]\nenabled = true\n";
  const fs::path out = work_ / "out";
  const auto r = study("scene = \"fem.toml\"\nforces = [0.05, 0.15]\nroute = \"linear\"\nfem = true\n", out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(json::parse(read_file(out / "force_0.05" / "fem" / "summary.json")).contains("scaled_from"));
  int compared = 0;
  for (const std::string stage : {"fem", "fem_lattice"})
    compared += expect_scaled_stage_is_a_fresh_solve(out / "force_0.15", stage, "../force_0.05", 3.0,
                                                     work_ / ("fresh_" + stage));
  EXPECT_GE(compared, 10);  // base, smoothed base, slice, its displacement, base traction: per stage
  // The study's seconds: the scaled run's FEM stages are its own record.
  const json s = json::parse(read_file(out / "study.json"));
  ASSERT_EQ(s["runs"].size(), 2u);
  for (const char* stage : {"fem", "fem_lattice"}) {
    EXPECT_TRUE(s["runs"][0]["seconds"].contains(stage)) << s["runs"][0]["seconds"];
    EXPECT_TRUE(s["runs"][1]["seconds"].contains(stage)) << s["runs"][1]["seconds"];
  }
}

// The FEM does not read the DEM's disorder: a vacancy sweep's second run
// (another fraction, another seed) takes the first run's FEM stages as they
// are (factor 1), the same as a fresh solve of its own scene.
TEST_F(Study, DisorderSweepReusesTheFirstRunsFemAndAFreshSolveAgrees) {
  std::ofstream(work_ / "fem.toml") << cvd::testing_support::tiny_scene << "[fem]\nenabled = true\n";
  const fs::path out = work_ / "out";
  const auto r = study("scene = \"fem.toml\"\nsweep = \"box.vacancy_fraction\"\nvalues = [0, 0.05]\n"
                       "route = \"linear\"\nfem = true\n", out);
  ASSERT_EQ(r.status, 0) << r.output;
  int compared = 0;
  for (const std::string stage : {"fem", "fem_lattice"})
    compared += expect_scaled_stage_is_a_fresh_solve(out / "box_vacancy_fraction_0.05", stage,
                                                     "../box_vacancy_fraction_0", 1.0, work_ / ("fresh_" + stage));
  EXPECT_GE(compared, 10);
}

// A seed ensemble: each swept value runs once per seed, every seed key set
// to the seed, into <value>/seed_<s>/; study.json's ensembles hold per value
// the mean, the sample standard deviation and the standard error of every
// metric, here checked against the runs' own compare/metrics.json (read with
// nlohmann, the statistics computed here), and the mean DEM profile against
// the runs' profile tables averaged here. The two seeds give two packings.
TEST_F(Study, SeedEnsembleMeansAndSpreadsAreThoseOfItsRuns) {
  const fs::path out = work_ / "out";
  const auto r = study("scene = \"tiny.toml\"\nsweep = \"box.vacancy_fraction\"\nvalues = [0.05, 0.1]\n"
                       "seeds = [1, 2]\nseed_keys = [\"box.vacancy_seed\"]\nroute = \"linear\"\n",
                       out);
  ASSERT_EQ(r.status, 0) << r.output;
  const json s = json::parse(read_file(out / "study.json"));
  ASSERT_EQ(s["runs"].size(), 4u);
  ASSERT_EQ(s["ensembles"].size(), 2u);
  const auto stats = [](const std::vector<double>& x) {
    const double mean = (x[0] + x[1]) / 2, sd = std::abs(x[0] - x[1]) / std::sqrt(2.0);
    return std::array<double, 3>{mean, sd, sd / std::sqrt(2.0)};
  };
  for (std::size_t v = 0; v < 2; ++v) {
    const json& e = s["ensembles"][v];
    SCOPED_TRACE(e["value"].dump());
    EXPECT_EQ(e["n"], 2);
    EXPECT_EQ(e["seed_keys"], json::array({"box.vacancy_seed"}));
    std::vector<json> dem;
    std::vector<std::vector<std::vector<double>>> profiles;
    std::vector<std::string> snaps;
    for (int k = 0; k < 2; ++k) {
      const json& run_entry = s["runs"][2 * v + k];
      const fs::path dir = out / (v == 0 ? "box_vacancy_fraction_0.05" : "box_vacancy_fraction_0.1") /
                           ("seed_" + std::to_string(k + 1));
      EXPECT_EQ(run_entry["seed"], k + 1);
      EXPECT_EQ(run_entry["value"], e["value"]);
      const std::string scene = read_file(dir / "scene.resolved.toml");
      EXPECT_NE(scene.find("vacancy_seed = " + std::to_string(k + 1) + "\n"), std::string::npos) << scene;
      dem.push_back(json::parse(read_file(dir / "compare" / "metrics.json"))["plane"]["sources"]["dem"]);
      profiles.push_back(cvd::testing_support::read_numeric_csv(dir / "compare" / "profile_base_dem.csv"));
      snaps.push_back(cvd::testing_support::snapshot_state(dir / "dem" / "initial.snap"));
    }
    EXPECT_NE(snaps[0], snaps[1]);  // another seed, another packing
    const auto expect_spread = [&](const json& got, const std::vector<double>& draws, const std::string& what) {
      const auto [mean, sd, sem] = stats(draws);
      EXPECT_NEAR(got["mean"].get<double>(), mean, 1e-12 * std::abs(mean) + 1e-300) << what;
      EXPECT_NEAR(got["sd"].get<double>(), sd, 1e-9 * sd + 1e-300) << what;
      EXPECT_NEAR(got["sem"].get<double>(), sem, 1e-9 * sem + 1e-300) << what;
      EXPECT_EQ(got["n"], 2) << what;
    };
    const json& got = e["metrics"]["dem"];
    expect_spread(got["fitted_force_over_applied"],
                  {dem[0]["fitted_force_over_applied"].get<double>(), dem[1]["fitted_force_over_applied"].get<double>()},
                  "F_B/F_app");
    EXPECT_GT(got["fitted_force_over_applied"]["sd"].get<double>(), 0.0);
    int misfits = 0;
    for (auto it = dem[0]["misfit"].begin(); it != dem[0]["misfit"].end(); ++it)
      for (auto m = it.value().begin(); m != it.value().end(); ++m, ++misfits)
        expect_spread(got["misfit"][it.key()][m.key()],
                      {m.value().get<double>(), dem[1]["misfit"][it.key()][m.key()].get<double>()},
                      it.key() + "." + m.key());
    EXPECT_GE(misfits, 4);
    std::string header;
    const auto mean_profile = cvd::testing_support::read_numeric_csv(out / e["profile_mean"].get<std::string>(), &header);
    EXPECT_EQ(header, "r,mean,sd,sem,n");
    ASSERT_EQ(mean_profile.size(), profiles[0].size());
    for (std::size_t row = 0; row < mean_profile.size(); ++row) {
      const auto [mean, sd, sem] = stats({profiles[0][row][1], profiles[1][row][1]});
      EXPECT_NEAR(mean_profile[row][0], profiles[0][row][0], 1e-9);
      EXPECT_NEAR(mean_profile[row][1], mean, 1e-9 * std::abs(mean) + 1e-15);
      EXPECT_NEAR(mean_profile[row][2], sd, 1e-9 * sd + 1e-15);
      EXPECT_NEAR(mean_profile[row][3], sem, 1e-9 * sem + 1e-15);
    }
  }
  const std::string page = read_file(out / "study.html");
  EXPECT_NE(page.find("<h2>Seed ensembles</h2>"), std::string::npos);
}

TEST_F(Study, BadStudyFilesExitTwoNamingLineAndKeyAndWriteNothing) {
  const fs::path out = work_ / "out";
  for (auto [text, expect] :
       {std::pair{"scene = \"tiny.toml\"\nforces = [1]\n", "study.toml:2: key 'forces'"},
        std::pair{"scene = \"tiny.toml\"\nforces = [1, -2]\n", "study.toml:2: key 'forces'"},
        std::pair{"scene = \"tiny.toml\"\nforces = [1, 2]\nforce = 3\n", "study.toml:3: key 'force'"},
        std::pair{"scene = \"none.toml\"\nforces = [1, 2]\n", "study.toml:1: key 'scene'"},
        std::pair{"forces = [1, 2]\n", "key 'scene'"},
        std::pair{"scene = \"tiny.toml\"\nforces = [1, 2]\nroute = \"fast\"\n", "study.toml:3: key 'route'"},
        // A swept key the scene parser does not know, named at the study's `sweep` line.
        std::pair{"scene = \"tiny.toml\"\nsweep = \"contact.muu\"\nvalues = [0, 1]\n",
                  "study.toml:2: key 'sweep': scene key 'contact.muu' = 0: unknown key; did you mean 'contact.mu'?"},
        // A value the scene parser refuses, named at the study's `values` line.
        std::pair{"scene = \"tiny.toml\"\nsweep = \"contact.mu\"\nvalues = [0.5, -1]\n",
                  "study.toml:3: key 'values': scene key 'contact.mu' = -1: must not be negative"},
        std::pair{"scene = \"tiny.toml\"\nsweep = \"box.n\"\nvalues = [3, 2.5]\n", "study.toml:3: key 'values'"},
        std::pair{"scene = \"tiny.toml\"\nsweep = \"box.n.x\"\nvalues = [3, 4]\n", "study.toml:2: key 'sweep'"},
        std::pair{"scene = \"tiny.toml\"\nsweep = \"contact.mu\"\nvalues = [1, 1]\n", "study.toml:3: key 'values'"},
        std::pair{"scene = \"tiny.toml\"\nsweep = \"contact.mu\"\n", "key 'values': missing"},
        std::pair{"scene = \"tiny.toml\"\nforces = [1, 2]\nsweep = \"contact.mu\"\n", "key 'forces'"},
        // Seed ensembles: both keys, two distinct seeds at least, seed keys of the scene, no force sweep.
        std::pair{"scene = \"tiny.toml\"\nsweep = \"contact.mu\"\nvalues = [0, 1]\nseeds = [1, 2]\n",
                  "study.toml:4: key 'seeds': given without seed_keys"},
        std::pair{"scene = \"tiny.toml\"\nsweep = \"contact.mu\"\nvalues = [0, 1]\nseeds = [1]\n"
                  "seed_keys = [\"box.vacancy_seed\"]\n",
                  "study.toml:4: key 'seeds': an ensemble needs at least two seeds"},
        std::pair{"scene = \"tiny.toml\"\nsweep = \"contact.mu\"\nvalues = [0, 1]\nseeds = [1, 1]\n"
                  "seed_keys = [\"box.vacancy_seed\"]\n",
                  "study.toml:4: key 'seeds': seed 1 given twice"},
        std::pair{"scene = \"tiny.toml\"\nsweep = \"contact.mu\"\nvalues = [0, 1]\nseeds = [1, 2]\n"
                  "seed_keys = [\"box.n\"]\n",
                  "study.toml:5: key 'seed_keys': 'box.n' is not a seed key"},
        std::pair{"scene = \"tiny.toml\"\nsweep = \"contact.mu\"\nvalues = [0, 1]\nseeds = [1, 2]\n"
                  "seed_keys = [\"box.other_seed\"]\n",
                  "study.toml:5: key 'seed_keys': scene key 'box.other_seed' = 1: unknown key"},
        std::pair{"scene = \"tiny.toml\"\nforces = [1, 2]\nseeds = [1, 2]\nseed_keys = [\"box.vacancy_seed\"]\n",
                  "study.toml:3: key 'seeds': a force sweep settles once"}}) {
    SCOPED_TRACE(text);
    const auto r = study(text, out);
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find(expect), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out));
  }
}

}  // namespace
