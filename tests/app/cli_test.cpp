// The command line lists what exists and checks a good scene with exit 0.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <sys/wait.h>

namespace {
struct Output {
  int status;
  std::string text;
};
Output run(const std::string& args) {
  const std::string cmd = "'" CVD_BINARY "' " + args + " 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  std::string text;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe.get())) text += buf.data();
  const int raw = pclose(pipe.release());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, text};
}
}  // namespace

TEST(CommandLine, HelpListsTheSubcommands) {
  const auto out = run("--help");
  EXPECT_EQ(out.status, 0);
  EXPECT_NE(out.text.find("check"), std::string::npos) << out.text;
  const auto sub = run("check --help");
  EXPECT_EQ(sub.status, 0);
  EXPECT_NE(sub.text.find("scene"), std::string::npos) << sub.text;
}

TEST(CommandLine, CheckPrintsTheDerivedNumbersOfTheDefaults) {
  const auto out = run("check '" CVD_SOURCE_DIR "/scenes/ref_L20_mu1.toml'");
  ASSERT_EQ(out.status, 0) << out.text;
  EXPECT_NE(out.text.find("particles             5488"), std::string::npos) << out.text;
  EXPECT_NE(out.text.find("t_c = 0.00703582"), std::string::npos) << out.text;
  EXPECT_NE(out.text.find("e = 0.838706"), std::string::npos) << out.text;
  EXPECT_NE(out.text.find("20.0919 d x 20.0919 d"), std::string::npos) << out.text;
  EXPECT_NE(out.text.find("dt/dt_max = 0.06202"), std::string::npos) << out.text;
}

TEST(CommandLine, CheckPrintsTheWorkEstimateOfEachStage) {
  const auto out = run("check '" CVD_SOURCE_DIR "/scenes/ref_L20_mu1.toml'");
  ASSERT_EQ(out.status, 0) << out.text;
  EXPECT_NE(out.text.find("# Work estimate"), std::string::npos) << out.text;
  // 2 x 14 x 14 x 14 particles; base and slice grids of 201 x 201 and 201 x 98 points at spacing 0.1.
  EXPECT_NE(out.text.find("dem                   5.49e+03 particles"), std::string::npos) << out.text;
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
    EXPECT_EQ(out.status, 2) << args << "\n" << out.text;
    EXPECT_NE(out.text.find("scene.toml:2: key 'box.n': the dem stage would need about 4.48e+04 particles"),
              std::string::npos) << out.text;
    EXPECT_NE(out.text.find("more than the 100 MiB allowed by --max-memory"), std::string::npos) << out.text;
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
    EXPECT_EQ(out.status, 2) << args << "\n" << out.text;
    EXPECT_NE(out.text.find(dir + "/file"), std::string::npos) << args << "\n" << out.text;
  }
}
