// The ramped load (load.ramp_steps): the loaded particles' external force
// follows F_app * k / ramp_steps step by step after the settle, and the relax
// stage cannot end before the load stands at F_app.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "app/scene.hpp"
#include "dem/engine.hpp"
#include "dem/packing.hpp"
#include "dem/protocol.hpp"

using namespace cvd::dem;

namespace {

DemConfig scene(const std::string& toml) { return cvd::app::parse_scene_string(toml, "<test>").dem; }

const char* small_ramped = R"(
[box]
n = 3
layers = 3
[load]
force = 2
ramp_steps = 5000
[dem]
settle_ke_tol = 1e-12
relax_ke_tol = 1e-10
force_tol = 1e-3
check_every = 200
)";

TEST(LoadRamp, TheLoadRisesLinearlyOverTheRampAndThenStays) {
  LoadRamp r{1000, 400, 3.0, {}};
  EXPECT_EQ(ramp_fraction(r, 1000), 0.0);
  EXPECT_EQ(ramp_fraction(r, 1100), 0.25);
  EXPECT_EQ(ramp_fraction(r, 1399), 399.0 / 400.0);
  EXPECT_EQ(ramp_fraction(r, 1400), 1.0);  // then exactly F_app, as the sudden load puts it
  EXPECT_EQ(ramp_fraction(r, 99999), 1.0);
  EXPECT_TRUE(r.holds_criterion_at(1400));
  EXPECT_FALSE(r.holds_criterion_at(1401));
  r.steps = 0;
  EXPECT_EQ(ramp_fraction(r, 1000), 1.0);
  EXPECT_FALSE(r.holds_criterion_at(1000));
}

TEST(LoadRamp, RelaxFollowsTheRampAndIsNotTestedBeforeItsEnd) {
  const DemConfig c = scene(small_ramped);
  Engine e(c, fcc_packing(c), 1);
  const auto loaded = loaded_particles(c.box, c.load.particles);
  const double per = c.load.force / static_cast<double>(loaded.size());
  std::int64_t settle_end = -1, checks_in_ramp = 0, quiet_in_ramp = 0;
  double worst = 0;
  ProtocolHooks hooks;
  hooks.initial_recorded = [&](const Snapshot& s, const StageSummary&) { settle_end = s.step; };
  // At every check of the relax: the load each loaded particle carries is
  // F_app / count times the fraction of the ramp done by this step.
  hooks.at_check = [&](const Engine& en, Stage stage, const StageSummary&) {
    if (stage != Stage::relax) return;
    const double k = static_cast<double>(en.step_count() - settle_end);
    const double expected = -per * std::min(1.0, k / static_cast<double>(c.load.ramp_steps));
    for (long i : loaded)
      worst = std::max(worst, std::fabs(en.particles().fext_z[static_cast<std::size_t>(i)] - expected));
  };
  hooks.progress = [&](const Progress& p) {
    if (p.stage != Stage::relax || p.step >= settle_end + c.load.ramp_steps) return;
    ++checks_in_ramp;
    // A packing at rest by the relax criterion while the load still rises.
    if (p.ke_per_particle < c.protocol.relax_ke_tol && p.max_force < c.protocol.force_tol) ++quiet_in_ramp;
  };
  const ProtocolResult r = run_protocol(e, c, loaded, hooks);
  std::printf("settle ends at %ld, relax at %ld; %ld checks inside the ramp, %ld of them quiet; "
              "largest load error %.3g mg\n",
              static_cast<long>(settle_end), static_cast<long>(r.relax.end_step),
              static_cast<long>(checks_in_ramp), static_cast<long>(quiet_in_ramp), worst);
  EXPECT_EQ(r.settle.end_step, settle_end);
  EXPECT_LT(worst, 1e-14 * per);
  EXPECT_EQ(checks_in_ramp, c.load.ramp_steps / c.protocol.check_every - 1);
  // The tolerances are loose enough that the packing meets them while the
  // load still rises (measured: at every check); the stage goes on regardless.
  EXPECT_GT(quiet_in_ramp, 0);
  // The first check the criterion may end it at is the one after the ramp's last step.
  EXPECT_GE(r.relax.end_step, settle_end + c.load.ramp_steps + c.protocol.check_every);
  for (long i : loaded) EXPECT_EQ(e.particles().fext_z[static_cast<std::size_t>(i)], -per);
  // The walls carry the weight and the whole load at the end (to the
  // residual net forces, force_tol each).
  double fz = 0;
  for (const auto& w : r.final_state.wall_contacts) fz += w.force[2];
  const double weight = static_cast<double>(e.particles().size()) * c.particle.mass * c.protocol.gravity;
  EXPECT_NEAR(fz, weight + c.load.force, static_cast<double>(e.particles().size()) * c.protocol.force_tol);
}

}  // namespace
