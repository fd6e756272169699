// `cvd fem` with fem.accuracy: summary.json records the request and what the
// error model chose for it; a request below the model's floor is said on
// stderr and recorded as limited, with the floor as the predicted error
// (docs/fem.md "Error model": Q2 floor 0.45 % at the finest measured scale
// s = 1); a scene without the key writes no such record.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace {

namespace fs = std::filesystem;

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// `cvd fem` on a tiny box; returns the exit status, with DIR and DIR.err.
int run_fem(const std::string& name, const std::string& fem_keys, std::string& dir) {
  const std::string scene = ::testing::TempDir() + "/" + name + ".toml";
  std::ofstream(scene) << "[box]\nn = 3\nlayers = 6\n[cg]\nspacing = 0.5\n[fem]\n" << fem_keys;
  dir = ::testing::TempDir() + "/" + name;
  fs::remove_all(dir);
  const int rc = std::system((std::string(CVD_BINARY) + " fem " + scene + " -o " + dir + " > " + dir + ".out 2> " +
                              dir + ".err").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(CvdFemAccuracy, SummaryRecordsTheRequestAndTheModelsLimit) {
  std::string dir;
  ASSERT_EQ(run_fem("fem_accuracy_floor", "accuracy = 0.001\n", dir), 0) << read_text(dir + ".err");
  const std::string err = read_text(dir + ".err");
  EXPECT_NE(err.find("fem.accuracy = 0.001 is finer than the error model can promise for Q2"), std::string::npos)
      << err;
  const auto j = nlohmann::json::parse(read_text(fs::path(dir) / "fem" / "summary.json"));
  ASSERT_TRUE(j.contains("accuracy")) << j.dump(2);
  EXPECT_DOUBLE_EQ(j["accuracy"]["requested"].get<double>(), 0.001);
  EXPECT_DOUBLE_EQ(j["accuracy"]["scale"].get<double>(), 1.0);
  EXPECT_NEAR(j["accuracy"]["predicted_error"].get<double>(), 0.0045, 1e-12);
  EXPECT_TRUE(j["accuracy"]["limited"].get<bool>());
  EXPECT_EQ(j["degree"].get<int>(), 2);
  bool warned = false;
  for (const auto& w : j["warnings"]) warned = warned || w.get<std::string>().find("fem.accuracy") != std::string::npos;
  EXPECT_TRUE(warned) << j["warnings"].dump();
  // The run's scene keeps the request (and not the sizes it stands for).
  const std::string resolved = read_text(fs::path(dir) / "scene.resolved.toml");
  EXPECT_NE(resolved.find("accuracy = 0.001"), std::string::npos) << resolved;
  EXPECT_EQ(resolved.find("element_size"), std::string::npos) << resolved;
}

TEST(CvdFemAccuracy, InsideTheModelNothingIsLimitedAndWithoutItNothingIsRecorded) {
  std::string dir;
  ASSERT_EQ(run_fem("fem_accuracy_inside", "accuracy = 0.01\n", dir), 0) << read_text(dir + ".err");
  EXPECT_EQ(read_text(dir + ".err").find("fem.accuracy"), std::string::npos);
  const auto j = nlohmann::json::parse(read_text(fs::path(dir) / "fem" / "summary.json"));
  EXPECT_FALSE(j["accuracy"]["limited"].get<bool>());
  EXPECT_NEAR(j["accuracy"]["predicted_error"].get<double>(), 0.01, 1e-12);
  // Q2 at 1 %: s = (0.01 / 6.0e-4)^(1/2.9).
  EXPECT_NEAR(j["accuracy"]["scale"].get<double>(), std::pow(0.01 / 6.0e-4, 1 / 2.9), 1e-9);

  ASSERT_EQ(run_fem("fem_accuracy_absent", "", dir), 0) << read_text(dir + ".err");
  const auto plain = nlohmann::json::parse(read_text(fs::path(dir) / "fem" / "summary.json"));
  EXPECT_FALSE(plain.contains("accuracy"));
  EXPECT_EQ(plain["degree"].get<int>(), 1);
}

}  // namespace
