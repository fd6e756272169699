// Every file in tests/app/bad_scenes/ is refused by `cvd check` with exit
// status 2 and one message naming the file, the line and the key, and with
// nothing written. Each file states what it expects in its header:
//   # expect-line: N      # expect-key: section.key      # expect: text
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

struct Expectation {
  std::string line, key, text;
};

Expectation read_expectation(const fs::path& p) {
  Expectation e;
  std::ifstream in(p);
  std::string l;
  const std::regex header(R"(# expect(-line|-key)?:\s*(.*))");
  while (std::getline(in, l) && l.rfind("# expect", 0) == 0) {
    std::smatch m;
    if (!std::regex_match(l, m, header)) continue;
    (m[1] == "-line" ? e.line : m[1] == "-key" ? e.key : e.text) = m[2];
  }
  return e;
}

struct Result {
  int status;
  std::string err;
};

// Runs cvd with a fresh empty working directory and returns its status and stderr.
Result run_cvd(const std::string& args, const fs::path& cwd) {
  const fs::path err = cwd.parent_path() / (cwd.filename().string() + ".stderr");
  const std::string cmd = "cd '" + cwd.string() + "' && '" CVD_BINARY "' " + args + " > /dev/null 2> '" +
                          err.string() + "'";
  const int raw = std::system(cmd.c_str());
  std::ifstream in(err);
  std::stringstream ss;
  ss << in.rdbuf();
  fs::remove(err);
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, ss.str()};
}

// Unique to this process and test, so that two suites can run at once.
fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("cvd_bad_scene_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

}  // namespace

class BadScene : public ::testing::TestWithParam<std::string> {};

TEST_P(BadScene, RefusedWithFileLineAndKey) {
  const fs::path scene = fs::path(CVD_SOURCE_DIR) / "tests/app/bad_scenes" / GetParam();
  const Expectation e = read_expectation(scene);
  ASSERT_FALSE(e.text.empty()) << "no '# expect:' header in " << scene;
  const fs::path cwd = fresh_dir(scene.stem().string());
  const Result r = run_cvd("check '" + scene.string() + "'", cwd);
  EXPECT_EQ(r.status, 2) << r.err;
  std::string where = scene.string();
  if (!e.line.empty()) where += ":" + e.line;
  where += ": ";
  if (!e.key.empty()) where += "key '" + e.key + "': ";
  EXPECT_NE(r.err.find("error: " + where), std::string::npos) << "stderr: " << r.err << "\nwanted: " << where;
  EXPECT_NE(r.err.find(e.text), std::string::npos) << "stderr: " << r.err << "\nwanted: " << e.text;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one message: " << r.err;
  EXPECT_TRUE(fs::is_empty(cwd)) << "something was written";
  fs::remove_all(cwd);
}

static std::vector<std::string> bad_scene_files() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(fs::path(CVD_SOURCE_DIR) / "tests/app/bad_scenes"))
    if (e.path().extension() == ".toml") names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

INSTANTIATE_TEST_SUITE_P(AllFiles, BadScene, ::testing::ValuesIn(bad_scene_files()),
                         [](const auto& param_info) {
                           std::string n = param_info.param.substr(0, param_info.param.size() - 5);
                           for (auto& ch : n) if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

TEST(BadSceneFiles, AtLeastFifteen) { EXPECT_GE(bad_scene_files().size(), 15u); }

TEST(BadInput, MissingFile) {
  const fs::path cwd = fresh_dir("missing");
  const Result r = run_cvd("check /nonexistent/scene.toml", cwd);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("error: /nonexistent/scene.toml: cannot read the scene file"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(cwd));
  fs::remove_all(cwd);
}

TEST(BadInput, UnreadableFile) {
  const fs::path cwd = fresh_dir("directory");
  const Result r = run_cvd("check '" + cwd.string() + "'", cwd);  // a directory is not a file
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
  fs::remove_all(cwd);
}

TEST(BadInput, UnknownSubcommandOrMissingArgument) {
  const fs::path cwd = fresh_dir("usage");
  EXPECT_EQ(run_cvd("frobnicate", cwd).status, 2);
  EXPECT_EQ(run_cvd("check", cwd).status, 2);
  EXPECT_TRUE(fs::is_empty(cwd));
  fs::remove_all(cwd);
}
