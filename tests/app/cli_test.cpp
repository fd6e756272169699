// The command line lists what exists and checks a good scene with exit 0.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "tests/support/test_support.hpp"

namespace {
// `cvd ARGS`: its exit status and its output, stdout and stderr together.
cvd::testing_support::CommandResult run(const std::string& args) {
  return cvd::testing_support::run_command("'" CVD_BINARY "' " + args);
}
}  // namespace

TEST(CommandLine, HelpListsTheSubcommands) {
  const auto out = run("--help");
  EXPECT_EQ(out.status, 0);
  EXPECT_NE(out.output.find("check"), std::string::npos) << out.output;
  const auto sub = run("check --help");
  EXPECT_EQ(sub.status, 0);
  EXPECT_NE(sub.output.find("scene"), std::string::npos) << sub.output;
}

TEST(CommandLine, CheckPrintsTheDerivedNumbersOfTheDefaults) {
  const auto out = run("check '" CVD_SOURCE_DIR "/scenes/ref_L20_mu1.toml'");
  ASSERT_EQ(out.status, 0) << out.output;
  EXPECT_NE(out.output.find("particles             5488"), std::string::npos) << out.output;
  EXPECT_NE(out.output.find("t_c = 0.00703582"), std::string::npos) << out.output;
  EXPECT_NE(out.output.find("e = 0.838706"), std::string::npos) << out.output;
  EXPECT_NE(out.output.find("20.0919 d x 20.0919 d"), std::string::npos) << out.output;
  EXPECT_NE(out.output.find("dt/dt_max = 0.06202"), std::string::npos) << out.output;
}

TEST(CommandLine, CheckPrintsTheWorkEstimateOfEachStage) {
  const auto out = run("check '" CVD_SOURCE_DIR "/scenes/ref_L20_mu1.toml'");
  ASSERT_EQ(out.status, 0) << out.output;
  EXPECT_NE(out.output.find("# Work estimate"), std::string::npos) << out.output;
  // 2 x 14 x 14 x 14 particles; base and slice grids of 201 x 201 and 201 x 98 points at spacing 0.1.
  EXPECT_NE(out.output.find("dem                   5.49e+03 particles"), std::string::npos) << out.output;
}

TEST(CommandLine, MaxMemoryRefusesAnOverBudgetSceneBeforeAnythingIsWritten) {
  // A 40 x 40 box of 14 layers: 44800 particles, about 175 MiB for the DEM.
  const std::string dir = ::testing::TempDir() + "cvd_cli_max_memory";
  ASSERT_EQ(std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "' && printf '[box]\\nn = 40\\n' > '" + dir +
                         "/scene.toml'").c_str()), 0);
  const std::string scene = "'" + dir + "/scene.toml'";
  EXPECT_EQ(run("check " + scene).status, 0);
  for (const std::string& args : {"--max-memory 100MiB check " + scene, "check " + scene + " --max-memory 100MiB",
                                  "--max-memory 100MiB dem " + scene + " -o '" + dir + "/run'"}) {
    const auto out = run(args);
    EXPECT_EQ(out.status, 2) << args << "\n" << out.output;
    EXPECT_NE(out.output.find("scene.toml:2: key 'box.n': the dem stage would need about 4.48e+04 particles"),
              std::string::npos) << out.output;
    EXPECT_NE(out.output.find("more than the 100 MiB allowed by --max-memory"), std::string::npos) << out.output;
  }
  EXPECT_EQ(run("check " + scene + " --max-memory 4GiB").status, 0);
  EXPECT_NE(std::system(("test -e '" + dir + "/run'").c_str()), 0) << "the refused dem stage wrote its directory";
}

TEST(CommandLine, OutputAtARegularFileIsBadInputInEverySubcommand) {
  const std::string dir = ::testing::TempDir() + "cvd_cli_output_file";
  ASSERT_EQ(std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "' && touch '" + dir + "/file'").c_str()), 0);
  const std::string scene = "'" CVD_SOURCE_DIR "/scenes/minimal.toml'", file = "'" + dir + "/file'";
  for (const std::string& args : {"dem " + scene + " -o " + file, "fem " + scene + " -o " + file,
                                  "lammps " + scene + " -o " + file, "run " + scene + " -o " + file,
                                  "demo -o " + file, "dem " + scene + " -o '" + dir + "/file/run'",
                                  "cg " + file, "compare " + file, "report " + file}) {
    const auto out = run(args);
    EXPECT_EQ(out.status, 2) << args << "\n" << out.output;
    EXPECT_NE(out.output.find(dir + "/file"), std::string::npos) << args << "\n" << out.output;
  }
}
