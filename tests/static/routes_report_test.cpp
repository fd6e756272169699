// `cvd report DIR` with DIR/bench/routes_vs_dynamics.csv: the section
// "Static routes: accuracy against time" shows the chart and the table of a
// small synthetic CSV (numbers as written, failures in bold), and a CSV that
// is not one is refused (exit 2, file and row named, no page). One test: the
// synthetic run's `cvd compare` and one report are most of its time.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tests/compare/synthetic_run.hpp"
#include "tests/support/test_support.hpp"

namespace fs = std::filesystem;
using cvd::testing_support::run_command;

namespace {

const char* header = "n,mu,force,route,settle_route,settle_s,response_s,wall_s,l2_misfit,max_misfit,methods,fell_back\n";

std::string page_of(const fs::path& dir) {
  std::ifstream f(dir / "report.html");
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

class RoutesReport : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cvd_routes_report_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    cvd::compare::testing::write_synthetic_run(dir_.string());
    const auto c = run_command("'" CVD_BINARY "' compare '" + dir_.string() + "'");
    ASSERT_EQ(c.status, 0) << c.output;
  }
  void TearDown() override { fs::remove_all(dir_); }
  cvd::testing_support::CommandResult report() { return run_command("'" CVD_BINARY "' report '" + dir_.string() + "'"); }
  fs::path dir_;
};

}  // namespace

TEST_F(RoutesReport, SectionShowsTheChartAndTheTableAndABadCsvIsRefused) {
  fs::create_directories(dir_ / "bench");
  std::ofstream(dir_ / "bench" / "routes_vs_dynamics.csv")
      << header << "7,1.0,0.01,linear,dynamics,55.7,1.75,2,nan-ish,0.0003,,False\n";
  const auto refused = report();
  EXPECT_EQ(refused.status, 2) << refused.output;
  EXPECT_NE(refused.output.find("routes_vs_dynamics.csv:2"), std::string::npos) << refused.output;
  EXPECT_NE(refused.output.find("l2_misfit"), std::string::npos) << refused.output;
  EXPECT_FALSE(fs::exists(dir_ / "report.html"));

  std::ofstream(dir_ / "bench" / "routes_vs_dynamics.csv")
      << header << "7,1.0,0.01,reference,dynamics,55.7,25.5,26,0,0,,False\n"
         "7,1.0,0.01,dynamics,dynamics,55.7,12.25,13,0.066,0.1,,False\n"
         "7,1.0,0.01,linear,dynamics,55.7,1.75,2,0.00017,0.0003,\"2 solves, 4 opened, 0 slid\",False\n"
         "7,1.0,100,reference,dynamics,55.7,30,31,0,0,,False\n"
         "7,1.0,100,linear,dynamics,55.7,1.5,2,0.4,0.5,\"1 solves, 0 opened, 0 slid\",False\n"
         "7,1.0,100,minimiser,dynamics,55.7,3,nan,nan,nan,failed (exit 1),failed\n"
         "7,0.0,1,minimiser,auto,1.6,0.5,1,2.5e-4,3e-4,response: minimiser (FIRE),True\n";
  const auto r = report();
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string page = page_of(dir_);
  EXPECT_NE(page.find("<h2>Static routes: accuracy against time</h2>"), std::string::npos);
  const auto start = page.find("<h2>Static routes"), end = page.find("<h2>", start + 1);
  EXPECT_EQ(count(page.substr(start, end - start), "<img"), 1u);  // the chart
  // The table: misfit (response time); above 1e-3 or fallen back in bold.
  EXPECT_NE(page.find("<td>1.70e-04 (1.75 s)</td>"), std::string::npos);
  EXPECT_NE(page.find("<b>6.60e-02 (12.2 s)</b>"), std::string::npos);
  EXPECT_NE(page.find("<b>4.00e-01 (1.5 s)</b>"), std::string::npos);
  EXPECT_NE(page.find("<b>2.50e-04 (0.5 s) fell back</b>"), std::string::npos);
  EXPECT_NE(page.find("<b>failed (3 s)</b>"), std::string::npos);  // a route that gave no answer
  EXPECT_NE(page.find("<td>dynamics 55.7 s</td><td>25.5 s</td>"), std::string::npos);
  EXPECT_NE(page.find("<td>auto 1.6 s</td><td>–</td>"), std::string::npos);
}
