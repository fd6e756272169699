// `cvd compare` and `cvd report` on a run directory written in the
// documented formats from known fields (tests/compare/synthetic_run.hpp):
// every number they report is checked against the factors the fields were
// built with, the page against headless Chromium, and bad input against
// exit status 2 with the file named and nothing written.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "compare/metrics.hpp"
#include "compare/run_dir_io.hpp"
#include "metrics_schema.hpp"
#include "synthetic_run.hpp"
#include "tests/support/test_support.hpp"

namespace cvd::compare {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

using Result = cvd::testing_support::CommandResult;
constexpr auto& run = cvd::testing_support::run_command;

std::string cvd() { return CVD_BINARY; }

using cvd::testing_support::read_file;

fs::path fresh_dir(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("cvd_compare_" + tag + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  return d;
}

class RunDirectory : public ::testing::Test {
 protected:
  // ctest runs each test in its own process: build only what a test needs.
  static void SetUpTestSuite() {
    dir_ = fresh_dir("synthetic");
    testing::write_synthetic_run(dir_.string(), truth_);
  }
  void SetUp() override {
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    if (name.find("Missing") != std::string::npos || name.find("CorruptStage") != std::string::npos) return;
    if (compare_.status < 0) compare_ = run(cvd() + " compare " + dir_.string());
    if (name.find("Report") != std::string::npos && name.find("Corrupt") == std::string::npos && report_.status < 0)
      report_ = run(cvd() + " report " + dir_.string());
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static fs::path dir_;
  static testing::SyntheticRun truth_;
  static Result compare_, report_;
};
fs::path RunDirectory::dir_;
testing::SyntheticRun RunDirectory::truth_;
Result RunDirectory::compare_{-1, ""}, RunDirectory::report_{-1, ""};

TEST_F(RunDirectory, CompareRecoversTheFactorsTheFieldsWereBuiltWith) {
  ASSERT_EQ(compare_.status, 0) << compare_.output;
  const json m = json::parse(read_file(dir_ / "compare" / "metrics.json"));
  const json& src = m["plane"]["sources"];
  // Like with like: DEM against the coarse-grained Boussinesq, FEM against the point field.
  EXPECT_EQ(src["dem"]["reference"], "boussinesq_cg");
  EXPECT_NEAR(src["dem"]["fitted_force_over_applied"].get<double>(), truth_.dem_factor, 1e-6);
  EXPECT_NEAR(src["dem"]["width_ratio"].get<double>(), 1.0, 1e-6);
  EXPECT_NEAR(src["fem"]["fitted_force_over_applied"].get<double>(), 1.0, 1e-6);
  EXPECT_NEAR(src["fem"]["width_ratio"].get<double>(), 1.0, 1e-6);
  EXPECT_NEAR(src["fem"]["misfit"]["boussinesq"]["relative_l2"].get<double>(), 0.0, 1e-6);
  EXPECT_NEAR(src["fem_lattice"]["fitted_force_over_applied"].get<double>(), truth_.lattice_factor, 1e-6);
  EXPECT_NEAR(src["fem_lattice"]["misfit"]["boussinesq"]["relative_max"].get<double>(), 1 - truth_.lattice_factor,
              1e-6);
  // The point field's interpolated width against 2 H sqrt(2^(2/5) - 1).
  EXPECT_NEAR(src["fem"]["width_ratio_formula"].get<double>(), 1.0, 1e-3);
  EXPECT_EQ(src["fem"]["shape"]["class"], "one-peak");
  // Base force maps. Like with like: the DEM map (built as 0.9 x the
  // base-force-kernel-smoothed Boussinesq) against the smoothed Boussinesq;
  // the FEM's nodal reactions smoothed with the same kernel against the DEM
  // map; the raw FEM traction against the point Boussinesq.
  const json& bf = m["base_force"]["sources"];
  EXPECT_EQ(bf["dem"]["reference"], "boussinesq_cg");
  EXPECT_NEAR(bf["dem"]["fitted_force_over_applied"].get<double>(), truth_.dem_base_force_factor, 1e-6);
  // (1e-7: the comparison tabulates the base stress at 0.05 d; the synthetic map used the closed form)
  EXPECT_NEAR(bf["dem"]["misfit"]["boussinesq_cg"]["relative_max"].get<double>(), 1 - truth_.dem_base_force_factor,
              1e-7);
  // Against the point field (kept, not like with like) the same map reads
  // 0.76 instead of 0.9 in this 4.2 d box: the kernel's reach is 3 d.
  EXPECT_EQ(bf["dem"]["point_references"]["like_with_like"], false);
  EXPECT_GT(std::abs(bf["dem"]["point_references"]["fitted_force_over_applied"].get<double>() -
                     truth_.dem_base_force_factor), 0.05);
  EXPECT_NEAR(bf["fem"]["fitted_force_over_applied"].get<double>(), 1.0, 1e-6);
  EXPECT_EQ(bf["fem"]["dem_profile_misfit_like_with_like"], false);
  const json& fs_ = bf["fem"]["smoothed"];
  // The reactions are the trapezoid quadrature of the point field, so their
  // smoothed map is the smoothed Boussinesq to the quadrature's accuracy.
  EXPECT_NEAR(fs_["fitted_force_over_applied"].get<double>(), 1.0, 2e-3);
  EXPECT_NEAR(fs_["dem_to_fem_ratio"].get<double>(), truth_.dem_base_force_factor, 2e-3);
  EXPECT_NEAR(fs_["dem_misfit"]["relative_max"].get<double>(), 1 - truth_.dem_base_force_factor, 3e-3);
  // The smoothed reactions integrate to the reactions' sum.
  EXPECT_NEAR(fs_["integral"].get<double>() / truth_.force, fs_["reaction_sum_over_applied"].get<double>(), 1e-5);
  // Side walls: the FEM walls are the Boussinesq field, the DEM walls 1.1 x it.
  EXPECT_NEAR(m["side_walls"]["side_xlo"]["fem"]["misfit_boussinesq"]["relative_l2"].get<double>(), 0.0, 1e-9);
  EXPECT_TRUE(m["side_walls"]["side_xlo"]["dem"].contains("misfit_boussinesq_cg"));
  EXPECT_NEAR(m["side_walls"]["side_yhi"]["dem"]["misfit_boussinesq"]["relative_l2"].get<double>(),
              truth_.dem_side_factor - 1, 1e-9);
  // The unsmoothed wall loads from the stage summaries, as a mean normal
  // stress over the wall (side x load height; compression positive).
  const json& set = m["settings"];
  const double height = set["z_load"].get<double>();
  const double x_wall_area = set["ly"].get<double>() * height, y_wall_area = set["lx"].get<double>() * height;
  const json& xlo = m["side_walls"]["side_xlo"];
  EXPECT_NEAR(xlo["dem"]["wall_contact_load"]["normal_per_area"].get<double>(), 0.3 / x_wall_area, 1e-12);
  EXPECT_NEAR(xlo["dem"]["wall_contact_load"]["vertical_over_applied"].get<double>(), 0.05 / truth_.force, 1e-12);
  EXPECT_FALSE(m["side_walls"]["side_xhi"]["dem"].contains("wall_contact_load"));  // not in the summary
  EXPECT_NEAR(xlo["fem"]["support_reaction_load"]["normal_per_area"].get<double>(), 0.2 / x_wall_area, 1e-12);
  EXPECT_NEAR(m["side_walls"]["side_xhi"]["fem"]["support_reaction_load"]["normal_per_area"].get<double>(),
              0.2 / x_wall_area, 1e-12);
  EXPECT_NEAR(m["side_walls"]["side_yhi"]["fem"]["support_reaction_load"]["normal_per_area"].get<double>(),
              -0.1 / y_wall_area, 1e-12);
  // The wall-normal component's mean: the DEM walls are 1.1 x Boussinesq's.
  EXPECT_NEAR(xlo["dem"]["mean_normal_stress"].get<double>(),
              truth_.dem_side_factor * xlo["fem"]["mean_normal_stress"].get<double>(), 1e-12);
  // Displacements: nu and G of each field, the DEM's nu is the scene's fitted nu.
  EXPECT_NEAR(m["displacement"]["fem"]["nu"].get<double>(), truth_.fem_nu, 1e-6);
  EXPECT_NEAR(m["displacement"]["fem"]["shear_modulus"].get<double>(), truth_.fem_g, 1e-6);
  EXPECT_NEAR(m["displacement"]["dem"]["nu"].get<double>(), truth_.dem_nu, 1e-6);
  EXPECT_NEAR(m["displacement"]["dem"]["shear_modulus"].get<double>(), truth_.dem_g, 1e-4);
  EXPECT_NEAR(m["scene"]["fitted_nu"].get<double>(), truth_.dem_nu, 1e-6);
  // Stage times and versions.
  EXPECT_EQ(m["timings_seconds"]["dem"].get<double>(), 12.0);
  EXPECT_EQ(m["timings_seconds"]["fem"].get<double>(), 2.0);
  EXPECT_GT(m["timings_seconds"]["compare"].get<double>(), 0.0);
  EXPECT_EQ(m["versions"]["dem.lammps_version"], "29Sep2021");
  for (const char* tool : {"cvd", "compiler", "deal.II", "gmsh"}) EXPECT_TRUE(m["versions"].contains(tool)) << tool;
  for (const auto& f : m["files"]) EXPECT_TRUE(fs::exists(dir_ / f["path"].get<std::string>())) << f;
}

// The verdict weighs the continua the run has, each by its like-with-like
// base-force misfit: the DEM map is 0.9 x the smoothed Boussinesq, so 10 %
// from Boussinesq and from the FEM (the point Boussinesq's reactions), and
// 1 - 0.9/0.95 from the lattice FEM (0.95 x Boussinesq). No isotropic
// continuum is within 5 %, the cubic one is not either (5.3 %): approximate.
TEST_F(RunDirectory, VerdictWeighsEveryContinuumByItsBaseForceMisfit) {
  ASSERT_EQ(compare_.status, 0) << compare_.output;
  const json m = json::parse(read_file(dir_ / "compare" / "metrics.json"));
  ASSERT_TRUE(m.contains("verdict")) << m.dump().substr(0, 400);
  const json& v = m["verdict"];
  const json& misfits = v["misfits"];
  EXPECT_NEAR(misfits["boussinesq"].get<double>(), 1 - truth_.dem_base_force_factor, 1e-6);
  EXPECT_NEAR(misfits["fem"].get<double>(), 1 - truth_.dem_base_force_factor, 3e-3);
  EXPECT_NEAR(misfits["fem_lattice"].get<double>(), 1 - truth_.dem_base_force_factor / truth_.lattice_factor, 3e-3);
  EXPECT_EQ(misfits["layer"], m["base_force"]["sources"]["dem"]["misfit"]["layer_cg"]["relative_l2"]);
  EXPECT_FALSE(misfits.contains("fitted_cubic"));  // cvd fit did not run
  // The class by the documented rule, from the misfits as written.
  double iso = 1e300, cubic = 1e300;
  for (const auto& [name, value] : misfits.items())
    (name == "fem_lattice" ? cubic : iso) = std::min(name == "fem_lattice" ? cubic : iso, value.get<double>());
  const std::string want = iso <= 0.05 ? "isotropic" : cubic <= 0.05 ? "anisotropic"
                           : std::min(iso, cubic) <= 0.2 ? "approximate" : "none";
  EXPECT_EQ(v["class"], want);
  EXPECT_EQ(v["best_anisotropic"]["continuum"], "fem_lattice");
  EXPECT_NE(compare_.output.find(v["text"].get<std::string>()), std::string::npos) << compare_.output;
}

TEST_F(RunDirectory, ReportIsOneSelfContainedPage) {
  ASSERT_EQ(compare_.status, 0) << compare_.output;
  ASSERT_EQ(report_.status, 0) << report_.output;
  EXPECT_NE(report_.output.find("report.html"), std::string::npos);
  const std::string page = read_file(dir_ / "report.html");
  EXPECT_EQ(page.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_EQ(page.find("http://"), std::string::npos);
  EXPECT_EQ(page.find("https://"), std::string::npos);
  int images = 0;  // every <img> carries its picture inline
  for (auto at = page.find("<img "); at != std::string::npos; at = page.find("<img ", at + 1)) {
    ++images;
    const auto src = page.find("src=\"", at);
    ASSERT_NE(src, std::string::npos);
    EXPECT_EQ(page.compare(src + 5, 22, "data:image/png;base64,"), 0) << page.substr(at, 80);
  }
  // maps, base maps (smoothed and raw), two profile charts, displacement, four side walls, and the
  // profiles along the axes and the diagonals of the three base maps (DEM, FEM lattice, FEM smoothed)
  EXPECT_EQ(images, 13);
  for (const char* text : {"Widths, fitted forces, misfits", "Time of each stage", "Side-wall normal stress",
                           "central slice", "matplotlib", "Anisotropy", "signed cos 4θ"})
    EXPECT_NE(page.find(text), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(dir_ / ".report.partial"));  // the script, its package and the page in the making
  // The page opens with the verdict, in the words metrics.json holds.
  const json m = json::parse(read_file(dir_ / "compare" / "metrics.json"));
  EXPECT_EQ(page.find("<h2>"), page.find("<h2>Verdict</h2>"));
  EXPECT_NE(page.find(m["verdict"]["text"].get<std::string>()), std::string::npos);
}

TEST_F(RunDirectory, ReportRendersInHeadlessChromium) {
  ASSERT_EQ(report_.status, 0) << report_.output;
  const char* chromium = "/usr/bin/chromium";
  ASSERT_TRUE(fs::exists(chromium)) << "Debian's chromium is needed (.ci/packages.txt)";
  const fs::path profile = fresh_dir("chromium_profile");
  const fs::path shot = fresh_dir("shot").string() + ".png";
  const std::string flags =
      " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking"
      " --disable-component-update --disable-sync --disable-dev-shm-usage --hide-scrollbars --user-data-dir=" +
      profile.string();
  const std::string url = "file://" + fs::absolute(dir_ / "report.html").string();
  const Result dom = run("timeout 90 " + std::string(chromium) + flags + " --dump-dom " + url);
  EXPECT_NE(dom.output.find("data-images-loaded=\"all\""), std::string::npos) << dom.output.substr(0, 2000);
  const Result s = run("timeout 90 " + std::string(chromium) + flags + " --window-size=1280,2400 --screenshot=" +
                       shot.string() + " " + url);
  ASSERT_TRUE(fs::exists(shot)) << s.output;
  // Non-blank: decode the PNG and look at the spread of its pixel values.
  const Result px = run(std::string(CVD_PYTHON) +
                        " -c \"import sys, matplotlib.image as m; a = m.imread(sys.argv[1])[..., :3];"
                        " print(a.shape[0], a.shape[1], float(a.std()), float((a.mean(axis=2) < 0.9).mean()))\" " +
                        shot.string());
  ASSERT_EQ(px.status, 0) << px.output;
  std::istringstream in(px.output);
  double h = 0, w = 0, spread = 0, inked = 0;
  in >> h >> w >> spread >> inked;
  EXPECT_EQ(w, 1280);
  EXPECT_GT(spread, 0.05) << px.output;
  EXPECT_GT(inked, 0.02) << px.output;  // more than a few lines of text: the charts drew
  fs::remove_all(profile);
  fs::remove(shot);
}

// Bad input: a copy of the run directory with one file broken.
fs::path broken_copy(const fs::path& from, const std::string& tag) {
  const fs::path d = fresh_dir(tag);
  fs::copy(from, d, fs::copy_options::recursive);
  fs::remove_all(d / "compare");
  fs::remove(d / "report.html");
  return d;
}

TEST_F(RunDirectory, MissingStageFileIsNamedWithStatusTwoAndNothingWritten) {
  const fs::path d = broken_copy(dir_, "missing");
  fs::remove(d / "fem" / "base.csv");
  const Result r = run(cvd() + " compare " + d.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find((d / "fem" / "base.csv").string()), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "compare" / "metrics.json"));
  const Result rep = run(cvd() + " report " + d.string());
  EXPECT_EQ(rep.status, 2) << rep.output;
  EXPECT_NE(rep.output.find("metrics.json"), std::string::npos) << rep.output;
  EXPECT_FALSE(fs::exists(d / "report.html"));
  fs::remove_all(d);
}

TEST_F(RunDirectory, CorruptStageFileIsNamedWithItsLine) {
  const fs::path d = broken_copy(dir_, "corrupt");
  {
    std::string text = read_file(d / "cg" / "base.csv");
    const auto second = text.find('\n', text.find('\n') + 1);  // end of line 2
    text.insert(second + 1, "0.1,0.2,0,abc,0,0,0,0,0\n");     // line 3
    std::ofstream(d / "cg" / "base.csv") << text;
  }
  const Result r = run(cvd() + " compare " + d.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find((d / "cg" / "base.csv").string() + ":3"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "compare" / "metrics.json"));
  // A wrong header is refused at line 1.
  std::ofstream(d / "cg" / "base_force.csv") << "x,y,fz\n0,0,1\n";
  std::ofstream(d / "cg" / "base.csv") << read_file(dir_ / "cg" / "base.csv");
  const Result h = run(cvd() + " compare " + d.string());
  EXPECT_EQ(h.status, 2) << h.output;
  EXPECT_NE(h.output.find("base_force.csv:1"), std::string::npos) << h.output;
  fs::remove_all(d);
}

TEST_F(RunDirectory, CorruptStageFileCutAtARowBoundaryIsRefused) {
  // Every line whole, the header intact: only the row count against the
  // scene's grid tells that rows are missing.
  for (const std::string name : {"cg/base.csv", "cg/base_force.csv", "cg/side_xlo.csv", "fem/base.csv"}) {
    const fs::path d = broken_copy(dir_, "cut_rows");
    const std::string text = read_file(d / name);
    std::size_t cut = text.size() - 1;
    for (int k = 0; k < 3; ++k) cut = text.rfind('\n', cut - 1);  // drop the last three rows
    std::ofstream(d / name) << text.substr(0, cut + 1);
    const Result r = run(cvd() + " compare " + d.string());
    EXPECT_EQ(r.status, 2) << name << ": " << r.output;
    EXPECT_NE(r.output.find((d / name).string() + ": "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("rows, but the scene's"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(d / "compare" / "metrics.json"));
    fs::remove_all(d);
  }
}

TEST_F(RunDirectory, SceneStringsAreEscapedInThePage) {
  // A scene name and a run-directory path that are markup: shown as text.
  const fs::path d = fresh_dir("markup_<b>bold");
  testing::SyntheticRun markup = truth_;
  markup.name = "<script>alert(1)</script>";
  testing::write_synthetic_run(d.string(), markup);
  const std::string q = "'" + d.string() + "'";
  ASSERT_EQ(run(cvd() + " compare " + q).status, 0);
  const Result r = run(cvd() + " report " + q);
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string page = read_file(d / "report.html");
  EXPECT_EQ(page.find("<script>alert(1)"), std::string::npos);
  EXPECT_EQ(page.find("markup_<b>"), std::string::npos);
  EXPECT_NE(page.find("<td>&lt;script&gt;alert(1)&lt;/script&gt;</td>"), std::string::npos);
  EXPECT_NE(page.find("markup_&lt;b&gt;bold"), std::string::npos);
  fs::remove_all(d);
}

// Every stage file records the content hash of its scene: a file of
// another scene is refused, naming it; the stage that refuses leaves its
// previous results whole.
TEST_F(RunDirectory, AStageFileOfAnotherSceneIsRefusedAndThePreviousResultsStayWhole) {
  ASSERT_EQ(compare_.status, 0) << compare_.output;
  const fs::path d = broken_copy(dir_, "other_scene");
  ASSERT_EQ(run(cvd() + " compare " + d.string()).status, 0);
  const std::string metrics = read_file(d / "compare" / "metrics.json");
  // The same stage files with another scene's hash (as another run's would be).
  const fs::path other = fresh_dir("other_scene_source");
  testing::SyntheticRun another = truth_;
  another.force = 2 * truth_.force;
  testing::write_synthetic_run(other.string(), another);
  for (const std::string name : {"cg/summary.json", "fem/summary.json", "dem/summary.json"}) {
    const std::string own = read_file(d / name);
    fs::copy_file(other / name, d / name, fs::copy_options::overwrite_existing);
    const Result r = run(cvd() + " compare " + d.string());
    EXPECT_EQ(r.status, 2) << name << ": " << r.output;
    EXPECT_NE(r.output.find((d / name).string() + ": made for another scene"), std::string::npos) << r.output;
    EXPECT_EQ(read_file(d / "compare" / "metrics.json"), metrics) << name;
    EXPECT_FALSE(fs::exists(d / ".compare.partial"));
    const Result rep = run(cvd() + " report " + d.string());  // the report checks them too
    EXPECT_EQ(rep.status, 2) << rep.output;
    EXPECT_NE(rep.output.find((d / name).string()), std::string::npos) << rep.output;
    EXPECT_FALSE(fs::exists(d / "report.html"));
    std::ofstream(d / name) << own;
  }
  // metrics.json of another scene stops the report.
  ASSERT_EQ(run(cvd() + " compare " + other.string()).status, 0);
  fs::copy_file(other / "compare" / "metrics.json", d / "compare" / "metrics.json",
                fs::copy_options::overwrite_existing);
  const Result rep = run(cvd() + " report " + d.string());
  EXPECT_EQ(rep.status, 2) << rep.output;
  EXPECT_NE(rep.output.find((d / "compare" / "metrics.json").string() + ": made for another scene"),
            std::string::npos)
      << rep.output;
  EXPECT_FALSE(fs::exists(d / "report.html"));
  EXPECT_FALSE(fs::exists(d / ".report.partial"));
  fs::remove_all(d);
  fs::remove_all(other);
}

TEST_F(RunDirectory, ASecondWriterIsRefusedByTheLaterStages) {
  const fs::path d = broken_copy(dir_, "locked");
  const int fd = ::open((d / ".cvd.lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);  // as a running cvd holds it
  for (const char* stage : {"compare", "report"}) {
    const Result r = run(cvd() + " " + stage + " " + d.string());
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("another cvd process is writing this run directory"), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(d / "compare"));
  EXPECT_FALSE(fs::exists(d / "report.html"));
  ::close(fd);
  fs::remove_all(d);
}

// `cvd fem` into a run directory of another scene is refused before it writes.
TEST_F(RunDirectory, FemIntoARunOfAnotherSceneIsRefused) {
  const fs::path d = broken_copy(dir_, "fem_other");
  const fs::path scene = d / "other.toml";
  std::ofstream(scene) << testing::synthetic_scene_toml(2 * truth_.force);
  const std::string fem_before = read_file(d / "fem" / "summary.json");
  const Result r = run(cvd() + " fem " + scene.string() + " -o " + d.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find((d / "scene.resolved.toml").string() + ": DIR holds a run of another scene"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(read_file(d / "fem" / "summary.json"), fem_before);
  EXPECT_FALSE(fs::exists(d / ".fem.partial"));
  fs::remove_all(d);
}

// The chart script on a full disk (/dev/full answers every write with
// ENOSPC): it names the page it could not write and the cause, and exits
// with the status by which `cvd report` tells a write failure from a chart
// failure; nothing is left under the page's names.
TEST_F(RunDirectory, AFullDiskStopsThePageNamingIt) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this system";
  ASSERT_EQ(compare_.status, 0) << compare_.output;
  const fs::path d = fresh_dir("full_disk");
  fs::create_directories(d);
  const fs::path page = d / "report.html", tmp = d / "report.html.tmp";
  fs::create_symlink("/dev/full", tmp);  // the script writes PAGE.tmp, then renames
  // The script from the source tree, with the reader package it imports (python/cvd_io).
  const Result r = run("PYTHONPATH=" + std::string(CVD_SOURCE_DIR) + "/python " + CVD_PYTHON + " " + CVD_SOURCE_DIR +
                       "/compare/report.py " + dir_.string() + " " + page.string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find(tmp.string() + ": cannot write: the disk is full (ENOSPC)"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(page));
  EXPECT_FALSE(fs::is_symlink(tmp));
  fs::remove_all(d);
}

TEST_F(RunDirectory, CorruptComparisonFilesStopTheReport) {
  ASSERT_EQ(compare_.status, 0);
  const fs::path d = broken_copy(dir_, "corrupt_report");
  fs::copy(dir_ / "compare", d / "compare", fs::copy_options::recursive);
  {
    const std::string text = read_file(d / "compare" / "metrics.json");
    std::ofstream(d / "compare" / "metrics.json") << text.substr(0, text.size() / 2);  // truncated
  }
  Result r = run(cvd() + " report " + d.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find((d / "compare" / "metrics.json").string()), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "report.html"));
  // Metrics intact but one of the tables it lists emptied.
  fs::copy_file(dir_ / "compare" / "metrics.json", d / "compare" / "metrics.json",
                fs::copy_options::overwrite_existing);
  std::ofstream(d / "compare" / "profile_base_dem.csv") << "";
  r = run(cvd() + " report " + d.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("profile_base_dem.csv"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "report.html"));
  fs::remove_all(d);
}

// metrics.json read through the records (compare/metrics.hpp) and written
// again gives the file back key for key: every key the comparison writes is
// one the records hold, and none is dropped or changed on the way.
TEST_F(RunDirectory, MetricsReadBackThroughTheRecordsKeyForKey) {
  ASSERT_EQ(compare_.status, 0) << compare_.output;
  const fs::path path = dir_ / "compare" / "metrics.json";
  const json original = json::parse(read_file(path));
  const MetricsFile m = read_metrics(path.string());
  EXPECT_EQ(json::parse(json(m).dump()), original);
  // Typed values are the file's.
  EXPECT_EQ(m.comparison.settings.force, original["settings"]["force"].get<double>());
  ASSERT_TRUE(m.comparison.plane.sources.has_value());
  EXPECT_EQ(m.comparison.plane.sources->at("dem").profile.fitted_force_over_applied,
            original["plane"]["sources"]["dem"]["fitted_force_over_applied"].get<double>());
}

// Every key of the file is in docs/comparison.md's table (read from the document).
TEST_F(RunDirectory, EveryMetricsKeyIsDocumented) {
  ASSERT_EQ(compare_.status, 0) << compare_.output;
  const auto doc = testing::documented_metrics_keys(std::string(CVD_SOURCE_DIR) + "/docs/comparison.md");
  ASSERT_GT(doc.size(), 50u);
  const json m = json::parse(read_file(dir_ / "compare" / "metrics.json"));
  const auto missing = testing::undocumented_metrics_keys(m, doc);
  std::string list;
  for (const auto& k : missing) list += k + "\n";
  EXPECT_TRUE(missing.empty()) << "undocumented keys:\n" << list;
}

// A key of the wrong type or missing is named with its path.
TEST_F(RunDirectory, MetricsOfAnotherSchemaNameTheKey) {
  ASSERT_EQ(compare_.status, 0) << compare_.output;
  json m = json::parse(read_file(dir_ / "compare" / "metrics.json"));
  const fs::path bad = fresh_dir("bad_metrics");
  fs::create_directories(bad);
  m["plane"]["sources"]["dem"]["fitted_force"] = "large";
  std::ofstream(bad / "metrics.json") << m.dump();
  try {
    read_metrics((bad / "metrics.json").string());
    ADD_FAILURE() << "a string fitted_force was read";
  } catch (const InputFileError& e) {
    EXPECT_NE(std::string(e.what()).find("plane.sources.dem.fitted_force"), std::string::npos) << e.what();
  }
  m["plane"]["sources"]["dem"].erase("fitted_force");
  m["settings"].erase("omega");
  std::ofstream(bad / "metrics.json") << m.dump();
  try {
    read_metrics((bad / "metrics.json").string());
    ADD_FAILURE() << "a file without settings.omega was read";
  } catch (const InputFileError& e) {
    EXPECT_NE(std::string(e.what()).find("settings.omega"), std::string::npos) << e.what();
  }
  fs::remove_all(bad);
}

}  // namespace
}  // namespace cvd::compare

namespace cvd::compare {
namespace {

TEST(ForceSweep, LinearRegimeOfTheFittedForces) {
  // DEM F_B/F_app = 1.30, 1.31, 1.29 up to 1 mg, then 1.8 at 10 mg; the FEM stays at 1.
  const std::vector<std::pair<double, double>> runs = {{0.01, 1.30}, {0.1, 1.31}, {1.0, 1.29}, {10.0, 1.8}};
  const fs::path root = fresh_dir("sweep");
  std::string dirs;
  for (const auto& [force, factor] : runs) {
    testing::SyntheticRun r;
    r.force = force;
    r.dem_factor = factor;
    const fs::path d = root / ("F" + std::to_string(force));
    testing::write_synthetic_run(d.string(), r);
    dirs += " " + d.string();
  }
  const Result res = run(cvd() + " compare" + dirs + " --sweep " + (root / "sweep.json").string());
  ASSERT_EQ(res.status, 0) << res.output;
  const json s = json::parse(read_file(root / "sweep.json"));
  const json& dem = s["linear_regime"]["dem"];
  EXPECT_EQ(dem["force_lo"].get<double>(), 0.01);
  EXPECT_EQ(dem["force_hi"].get<double>(), 1.0);
  EXPECT_EQ(dem["runs"].get<int>(), 3);
  EXPECT_NEAR(dem["mean_ratio"].get<double>(), 1.30, 1e-5);
  EXPECT_EQ(s["linear_regime"]["fem"]["force_hi"].get<double>(), 10.0);
  // A sweep over a directory without a comparison names the missing file.
  fs::remove_all(root / "F10.000000" / "fem");
  const Result bad = run(cvd() + " compare" + dirs);
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_NE(bad.output.find("F10.000000"), std::string::npos) << bad.output;
  fs::remove_all(root);
}

}  // namespace
}  // namespace cvd::compare
