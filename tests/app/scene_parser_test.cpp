// Scene parsing: defaults, inheritance rules, and the resolved-scene round trip.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "app/errors.hpp"
#include "app/scene.hpp"
#include "dem/derived.hpp"

using namespace cvd;
using cvd::app::parse_scene_string;

TEST(SceneParser, EmptySceneTakesTheDocumentedDefaults) {
  const auto s = parse_scene_string("", "empty.toml");
  EXPECT_EQ(s.dem.box.nx, 7);
  EXPECT_EQ(s.dem.box.ny, 7);
  EXPECT_EQ(s.dem.box.layers, 14);
  EXPECT_DOUBLE_EQ(s.dem.contact.kn, 1e5);
  EXPECT_DOUBLE_EQ(s.dem.contact.gamma_t, 25);
  EXPECT_DOUBLE_EQ(s.dem.load.force, 1.0);
  EXPECT_EQ(s.dem.load.particles, 2);
  EXPECT_EQ(s.dem.load.ramp_steps, 0);  // the sudden load of docs/model.md §5
  EXPECT_DOUBLE_EQ(s.cg.omega, 1.0);
  EXPECT_DOUBLE_EQ(s.cg.spacing, 0.1);
  // dt = t_c / 50 by default.
  EXPECT_NEAR(s.dem.protocol.dt, dem::collision_time(1e5, 50, 0.5) / 50, 1e-18);
}

TEST(SceneParser, ThreeLineSceneIsEnough) {
  const auto s = parse_scene_string("[box]\nn = 14\n[contact]\nmu = 0\n", "tiny.toml");
  EXPECT_EQ(s.dem.box.nx, 14);
  EXPECT_EQ(s.dem.box.ny, 14);
  EXPECT_EQ(dem::particle_count(s.dem.box), 5488);
  EXPECT_DOUBLE_EQ(s.dem.contact.mu, 0.0);
  for (const auto& w : s.dem.wall) EXPECT_DOUBLE_EQ(w.mu, 0.0);  // wall friction follows mu
}

TEST(SceneParser, TangentialValuesFollowNormalOnesUnlessGiven) {
  auto s = parse_scene_string("[contact]\nkn = 2e5\ngamma_n = 40\n", "a.toml");
  EXPECT_DOUBLE_EQ(s.dem.contact.kt, 2e5);
  EXPECT_DOUBLE_EQ(s.dem.contact.gamma_t, 20);
  s = parse_scene_string("[contact]\nkn = 2e5\nkt = 1e5\n", "b.toml");
  EXPECT_DOUBLE_EQ(s.dem.contact.kt, 1e5);
}

TEST(SceneParser, WallLawsInheritContactThenWallsThenSides) {
  const auto s = parse_scene_string(
      "[contact]\nmu = 0.5\n[walls]\nmu = 0.3\n[walls.sides]\nmu = 0.0\n[walls.xhi]\nmu = 0.7\n",
      "w.toml");
  EXPECT_DOUBLE_EQ(s.dem.wall[int(dem::Wall::base)].mu, 0.3);
  EXPECT_DOUBLE_EQ(s.dem.wall[int(dem::Wall::xlo)].mu, 0.0);
  EXPECT_DOUBLE_EQ(s.dem.wall[int(dem::Wall::xhi)].mu, 0.7);
  EXPECT_DOUBLE_EQ(s.dem.wall[int(dem::Wall::yhi)].mu, 0.0);
  EXPECT_DOUBLE_EQ(s.dem.contact.mu, 0.5);
}

TEST(SceneParser, RectangularBox) {
  const auto s = parse_scene_string("[box]\nnx = 7\nny = 70\n", "r.toml");
  EXPECT_EQ(s.dem.box.nx, 7);
  EXPECT_EQ(s.dem.box.ny, 70);
  EXPECT_NEAR(dem::derive(s.dem).ly, 99.29, 5e-3);
}

TEST(SceneParser, ResolvedSceneParsesBackToTheSameSettings) {
  const auto s = parse_scene_string(
      "name = \"rt\"\n[box]\nnx = 9\nny = 11\nlayers = 6\n[contact]\nmu = 0.4\nkn = 3e5\n"
      "[walls.base]\nmu = 0\n[load]\nforce = 12.5\nparticles = 4\nramp_steps = 20000\n[cg]\nlayers = [1, 3]\n"
      "heights = [2.5]\nomega_sweep = [0.5, 1, 2]\n[fem]\nmaterial = \"cubic\"\nC11 = 3\n"
      "C12 = 1\nC44 = 0.7\ndegree = 2\n",
      "rt.toml");
  const std::string text = app::resolved_scene_toml(s);
  const auto r = parse_scene_string(text, "resolved.toml");
  const std::string again = app::resolved_scene_toml(r);
  EXPECT_EQ(again.substr(again.find('\n')), text.substr(text.find('\n')));  // same after the header
  EXPECT_EQ(r.dem.box.ny, 11);
  EXPECT_EQ(r.dem.load.ramp_steps, 20000);
  EXPECT_DOUBLE_EQ(r.dem.protocol.dt, s.dem.protocol.dt);
  EXPECT_DOUBLE_EQ(r.dem.wall[0].mu, 0.0);
  EXPECT_DOUBLE_EQ(r.dem.wall[1].mu, 0.4);
  EXPECT_EQ(r.cg.layers, (std::vector<int>{1, 3}));
  EXPECT_DOUBLE_EQ(r.fem.c44, 0.7);
  EXPECT_EQ(r.fem.degree, 2);
}

TEST(SceneParser, PoissonRatioNearHalfWarns) {
  const auto s = parse_scene_string("[fem]\nnu = 0.49\n", "n.toml");
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("use fem.degree = 2"), std::string::npos);
  const auto q2 = parse_scene_string("[fem]\nnu = 0.49\ndegree = 2\n", "n2.toml");
  ASSERT_EQ(q2.warnings.size(), 1u);
  EXPECT_EQ(q2.warnings[0].find("use fem.degree = 2"), std::string::npos);
}

TEST(SceneParser, EveryShippedSceneIsValid) {
  int count = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(CVD_SOURCE_DIR) + "/scenes")) {
    if (e.path().extension() != ".toml") continue;
    EXPECT_NO_THROW(app::parse_scene_file(e.path().string())) << e.path();
    ++count;
  }
  EXPECT_GT(count, 0);
}
