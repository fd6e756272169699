// Force balance of the scene's box: the supports' reactions (consistent
// nodal forces r = K u - f) add up to F_app, for bonded and sliding walls,
// and the base traction map integrates to the base's share.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/config.hpp"
#include "app/fem_box_scene.hpp"
#include "fem/box_problem.hpp"

namespace cvd::fem {
namespace {

dem::DemConfig small_scene(double wall_mu) {
  dem::DemConfig d;
  d.box = {3, 3, 5};
  d.load.force = 2.5;
  for (auto& w : d.wall) w.mu = wall_mu;
  return d;
}

struct BoxRun {
  SolveReport report;
  std::vector<BaseTraction> traction;
};

BoxRun solve(const dem::DemConfig& dem, FemConfig f) {
  f.mesh = MeshSource::dealii;
  f.element_size = 0.8;
  f.load_element_size = 0.25;
  f.solver = Solver::cg_amg;
  f.tolerance = 1e-12;
  std::vector<std::string> warnings;
  ElasticBox box(box_problem(app::fem_box_scene(dem), f, "", warnings));
  box.run();
  return {box.report(), box.base_traction()};
}

void expect_balance(const BoxRun& r, double F) {
  Vec3 sum{};
  for (const unsigned id : support_boundaries)
    for (int c = 0; c < 3; ++c) sum[c] += r.report.reaction[id][c];
  EXPECT_NEAR(sum[2], F, 1e-8 * F);
  EXPECT_NEAR(sum[0], 0.0, 1e-8 * F);
  EXPECT_NEAR(sum[1], 0.0, 1e-8 * F);
  EXPECT_NEAR(r.report.applied_load[2], -F, 1e-12 * F);
  // The base map carries exactly the base reaction: sum t_z * area = R_base,z.
  double base = 0;
  for (const auto& n : r.traction) base += n.t_z() * n.area;
  EXPECT_NEAR(base, r.report.reaction[BoundaryId::base][2], 1e-10 * F);
}

TEST(Reactions, BondedWallsCarryTheLoad) {
  const auto dem = small_scene(1.0);  // friction: bonded everywhere
  const BoxRun r = solve(dem, {});
  expect_balance(r, 2.5);
  // bonded sides carry part of the weight
  EXPECT_GT(r.report.reaction[BoundaryId::xlo][2], 0.01 * 2.5);
  EXPECT_LT(r.report.reaction[BoundaryId::base][2], 2.5);
}

TEST(Reactions, SlidingSidesPassEverythingToTheBase) {
  const auto dem = small_scene(0.0);  // frictionless: sliding everywhere
  FemConfig f;
  f.degree = 2;
  const BoxRun r = solve(dem, f);
  expect_balance(r, 2.5);
  // A sliding wall takes no vertical force, so the base takes all of it.
  for (const unsigned id : {BoundaryId::xlo, BoundaryId::xhi, BoundaryId::ylo, BoundaryId::yhi})
    EXPECT_NEAR(r.report.reaction[id][2], 0.0, 1e-8);
  EXPECT_NEAR(r.report.reaction[BoundaryId::base][2], 2.5, 1e-8 * 2.5);
}

TEST(Reactions, WallConditionFollowsFrictionUnlessOverridden) {
  EXPECT_EQ(face_condition(WallCondition::automatic, 0.5), FaceCondition::bonded);
  EXPECT_EQ(face_condition(WallCondition::automatic, 0.0), FaceCondition::sliding);
  EXPECT_EQ(face_condition(WallCondition::sliding, 0.5), FaceCondition::sliding);
  EXPECT_EQ(face_condition(WallCondition::bonded, 0.0), FaceCondition::bonded);
  dem::DemConfig d = small_scene(0.0);
  d.wall[static_cast<int>(dem::Wall::base)].mu = 1.0;
  std::vector<std::string> w;
  const auto p = box_problem(app::fem_box_scene(d), FemConfig{}, "", w);
  EXPECT_EQ(p.faces[BoundaryId::base], FaceCondition::bonded);
  EXPECT_EQ(p.faces[BoundaryId::xlo], FaceCondition::sliding);
  EXPECT_EQ(p.faces[BoundaryId::top], FaceCondition::free);
  // The box height is the load point: the top particle centres above the base.
  EXPECT_NEAR(p.box.height, 0.5 + (5 - 1) * std::sqrt(2.0) / 2, 1e-12);
}

}  // namespace
}  // namespace cvd::fem
