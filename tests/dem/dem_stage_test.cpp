// The DEM stage as one step (dem/dem_stage.hpp): a response from another
// run's settled state is the fresh run's response, bit for bit, on every
// route that takes one over; and at rest the base carries the weight and the
// load (force balance of a frictionless box, docs/model.md §5).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "app/scene.hpp"
#include "dem/dem_stage.hpp"
#include "dem/packing.hpp"

namespace cvd::dem {
namespace {

DemConfig config(const std::string& route, double mu) {
  const std::string text = "[box]\nn = 2\nlayers = 3\n[contact]\nmu = " + std::to_string(mu) +
                           "\n[load]\nforce = 2\n[dem]\nroute = \"" + route + "\"\n";
  return app::parse_scene_string(text, "<test>").dem;
}

// The stage from the lattice; `settled` receives the settled state as a
// checkpoint (what --keep-settled writes).
StageResult fresh(const DemConfig& c, Checkpoint* settled) {
  Engine e(c, fcc_packing(c), 1);
  ProtocolHooks hooks;
  hooks.initial_recorded = [&](const Snapshot&, const StageSummary& s) {
    if (settled) *settled = capture_checkpoint(e, "scene", Stage::relax, s);
  };
  return settle_and_load(e, c, StageStart{}, hooks, [](const std::string&) {});
}

void expect_same_positions(const Snapshot& a, const Snapshot& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(a.position[i][k], b.position[i][k]) << i;
}

class FromSettled : public ::testing::TestWithParam<const char*> {};

TEST_P(FromSettled, GivesTheFreshRunsResponse) {
  // Dynamics settles both the dynamics and the linear route: a settled state
  // taken over from a dynamics run is the very state their own settle reaches.
  Checkpoint settled;
  const StageResult whole = fresh(config("dynamics", 0.5), &settled);
  const DemConfig c = config(GetParam(), 0.5);
  const StageResult reference = std::string(GetParam()) == "dynamics" ? whole : fresh(c, nullptr);

  Engine e(c, fcc_packing(c), 1);
  StageStart start;
  start.settled = &settled;
  start.settled_file = "SRC/dem/settled.bin";
  start.settled_dir = "SRC";
  const StageResult taken = settle_and_load(e, c, start, {}, [](const std::string&) {});
  expect_same_positions(taken.states.initial, reference.states.initial);
  expect_same_positions(taken.states.final_state, reference.states.final_state);
  EXPECT_EQ(taken.summary.settled_from, "SRC");
  EXPECT_EQ(taken.summary.settle_seconds, 0.0);
  EXPECT_EQ(taken.summary.route, reference.summary.route);
  EXPECT_EQ(taken.summary.settle.end_step, reference.summary.settle.end_step);
}

INSTANTIATE_TEST_SUITE_P(Routes, FromSettled, ::testing::Values("dynamics", "linear"));

TEST(DemStage, TheBaseCarriesTheWeightAndTheLoadAtRestOnEveryRoute) {
  for (const char* route : {"dynamics", "linear", "minimiser", "auto"}) {
    SCOPED_TRACE(route);
    const DemConfig c = config(route, 0.0);
    const StageResult r = fresh(c, nullptr);
    const DemSummary& s = r.summary;
    // Each particle weighs 1 mg (docs/model.md §1); with no friction the side
    // walls push horizontally only. At rest every particle's net force is
    // below force_tol, which bounds the imbalance.
    const double weight = static_cast<double>(s.particles), bound = s.particles * c.protocol.force_tol;
    EXPECT_NEAR(-s.wall_force_initial[0][2], weight, bound);
    EXPECT_NEAR(-s.wall_force_final[0][2], weight + c.load.force, bound);
    EXPECT_EQ(s.loaded.size(), static_cast<std::size_t>(c.load.particles));
    EXPECT_LT(s.max_residual_force, c.protocol.force_tol);
  }
}

}  // namespace
}  // namespace cvd::dem
