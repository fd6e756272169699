// A static solve stops at any balance of forces, and an unstable one passes
// that test too (docs/static_routes.md). Two frictionless spheres stacked
// on the floor, the upper one 7e-8 d off the vertical: every net force is
// below the static solve's tolerance (a tenth of dem.force_tol = 1e-6 mg),
// so FIRE accepts the stack at once. The hold's damped dynamics then leaves
// it (the offset grows about as cosh(t sqrt(g/d)); its checks every 5000
// steps, 0.7 sqrt(d/g), see it move), and the route has to hand the moving
// state back to FIRE. The only stable state of two frictionless spheres on a frictionless
// floor is side by side on it: both centres at 0.5 d less the floor's
// overlap mg/k_n, and a drop of the upper sphere's height by about 1 d.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "app/scene.hpp"
#include "dem/engine.hpp"
#include "dem/static/static_route.hpp"

using namespace cvd::dem;

namespace {

TEST(StaticRouteUnstableBalance, AHoldThatLeavesTheBalanceHandsTheStateBackToFire) {
  const DemConfig c = cvd::app::parse_scene_string(R"(
[box]
n = 3
layers = 4
[contact]
mu = 0
[load]
force = 0
[dem]
route = "auto"
force_tol = 1e-6
check_every = 5000
max_steps = 400000
)", "<test>").dem;
  const double k_n = c.contact.kn, d = c.particle.diameter;
  const double offset = 7e-8 * d;
  Particles p;
  p.resize(2);  // zeroes every field
  for (int i = 0; i < 2; ++i) {
    p.radius[i] = 0.5 * d;
    p.mass[i] = 1;
  }
  // Each overlap carries the weight above it: the floor two spheres', the
  // pair the upper one's.
  p.z[0] = 0.5 * d - 2 / k_n;
  p.x[1] = offset;
  p.z[1] = p.z[0] + std::sqrt(std::pow(d - 1 / k_n, 2) - offset * offset);
  const double z_top = p.z[1];

  Engine e(c, p, 1);
  const StaticRouteResult r = run_static_route(e, c, {}, {}, [](const std::string&) {});
  ASSERT_EQ(r.stages.size(), 2u);
  const DemSummary::RouteStage& settle = r.stages[0];
  EXPECT_FALSE(settle.fell_back) << settle.reason;
  EXPECT_EQ(settle.method, "minimiser (FIRE)");
  // The first hold left the stack; a later solve found a state the hold
  // confirmed.
  std::printf("settle: %d rounds of FIRE and a hold, %d FIRE steps, %lld hold steps\n", settle.rounds,
              settle.iterations, static_cast<long long>(settle.hold_steps));
  EXPECT_GE(settle.rounds, 2) << settle.reason;
  EXPECT_LE(settle.rounds, 4);
  const Particles& q = e.particles();
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(q.z[i], 0.5 * d - 1 / k_n, 1e-8 * d) << "sphere " << i;
  EXPECT_GT(std::hypot(q.x[1] - q.x[0], q.y[1] - q.y[0]), (1 - 2e-5) * d);
  EXPECT_NEAR(z_top - q.z[1], d, 1e-4 * d);
}

}  // namespace
