// `cvd report DIR` with DIR/bench/routes_vs_dynamics.csv: the section
// "Static routes: accuracy against time" shows the chart and the table of a
// small synthetic CSV (numbers as written, failures in bold), and a CSV that
// is not one is refused (exit 2, file and row named, no page); a CSV with the
// quasi-static reference's columns gets a second panel, both misfits in each
// cell and the path dependence, an old one keeps its single misfit. One test:
// the synthetic run's `cvd compare` and the reports are most of its time.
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

std::string page_of(const fs::path& dir) { return cvd::testing_support::read_file(dir / "report.html"); }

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
  EXPECT_EQ(page.find("quasi-static"), std::string::npos);  // an old CSV: no such columns

  // With the quasi-static reference (columns after the quoted methods, which hold commas).
  const std::string qs_header = "n,mu,force,route,settle_route,settle_s,response_s,wall_s,l2_misfit,max_misfit,"
                                "methods,fell_back,l2_vs_quasistatic,max_vs_quasistatic\r\n";
  std::ofstream(dir_ / "bench" / "routes_vs_dynamics.csv")
      << qs_header << "7,1.0,1,linear,dynamics,55.7,1.6,2,0.0031,0.004,\"1 solves, 0 opened, 0 slid\",False,0.5e-x,1\r\n";
  const auto refused_qs = report();
  EXPECT_EQ(refused_qs.status, 2) << refused_qs.output;
  EXPECT_NE(refused_qs.output.find("routes_vs_dynamics.csv:2: '0.5e-x' is not a number (l2_vs_quasistatic)"),
            std::string::npos)
      << refused_qs.output;
  std::ofstream(dir_ / "bench" / "routes_vs_dynamics.csv")
      << qs_header << "7,1.0,1,reference,dynamics,55.7,10.3,11,0,0,,False,0.0032,0.004\r\n"
         "7,1.0,1,quasistatic,dynamics,55.7,8.4,9,0.0032,0.004,load ramped over 20000 steps,False,0,0\r\n"
         "7,1.0,1,linear,dynamics,55.7,1.6,2,0.0031,0.004,\"1 solves, 0 opened, 0 slid\",False,0.00024,0.0003\r\n"
         "7,1.0,0.01,reference,dynamics,55.7,25.5,26,0,0,,False,nan,nan\r\n"
         "7,1.0,0.01,auto,dynamics,55.7,0.23,1,0.00013,0.0002,response: minimiser (FIRE),False,nan,nan\r\n";
  const auto both = report();
  ASSERT_EQ(both.status, 0) << both.output;
  const std::string page2 = page_of(dir_);
  const auto start2 = page2.find("<h2>Static routes"), end2 = page2.find("<h2>", start2 + 1);
  const std::string section = page2.substr(start2, end2 - start2);
  EXPECT_EQ(count(section, "<img"), 1u);  // one chart, two panels
  EXPECT_NE(section.find("<th>quasi-static response</th><th>path: reference vs quasi-static</th>"), std::string::npos);
  // F = 1: against the protocol reference (bold, above 1e-3) / against the quasi-static one.
  EXPECT_NE(section.find("<td><b>3.10e-03</b> / 2.40e-04 (1.6 s)</td>"), std::string::npos) << section;
  EXPECT_NE(section.find("<td>10.3 s</td><td>8.4 s</td><td>3.20e-03</td>"), std::string::npos) << section;
  // F = 0.01 has no quasi-static reference.
  EXPECT_NE(section.find("<td>25.5 s</td><td>–</td><td>–</td>"), std::string::npos) << section;
  EXPECT_NE(section.find("<td>1.30e-04 / – (0.23 s)</td>"), std::string::npos) << section;
}
