// The command line lists what exists and checks a good scene with exit 0.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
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
