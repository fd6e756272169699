// The static routes with spread sizes (docs/static_routes.md): `auto`
// settles a polydisperse packing by damped dynamics, bit for bit the
// dynamics route's settled state, says why in its settle stage, and its
// static response is an equilibrium of the DEM's own forces (compute_forces,
// not the solver's bookkeeping) whose walls carry the weight and the load.
#include <gtest/gtest.h>

#include <cstdio>

#include "app/scene.hpp"
#include "dem/engine.hpp"
#include "dem/packing.hpp"
#include "dem/pair_kernel.hpp"
#include "dem/protocol.hpp"
#include "dem/static/minimiser.hpp"
#include "dem/static/static_route.hpp"

using namespace cvd::dem;

namespace {

DemConfig scene(const std::string& toml) { return cvd::app::parse_scene_string(toml, "<test>").dem; }

TEST(StaticRouteSpreadSizes, AutoSettlesByDynamicsThenRespondsStatically) {
  const DemConfig c = scene(R"(
[box]
n = 3
layers = 4
size_spread = 0.05
size_seed = 3
[contact]
mu = 0
[load]
force = 2
[dem]
route = "auto"
settle_ke_tol = 1e-8
relax_ke_tol = 1e-8
force_tol = 1e-2
check_every = 500
max_steps = 400000
)");
  const Particles lattice = fcc_packing(c);
  ASSERT_FALSE(uniform_spheres(lattice));
  const auto loaded = loaded_particles(c.box, c.load.particles);

  Engine dyn(c, lattice, 1);
  const ProtocolResult reference = run_protocol(dyn, c, loaded, {});

  Engine e(c, lattice, 1);
  std::vector<std::string> notes;
  const StaticRouteResult r = run_static_route(e, c, loaded, {}, [&](const std::string& n) { notes.push_back(n); });
  ASSERT_EQ(r.stages.size(), 2u);
  EXPECT_EQ(r.stages[0].method, "dynamics");
  EXPECT_EQ(r.stages[0].reason, spread_sizes_settle_reason);
  EXPECT_FALSE(r.stages[0].fell_back);
  EXPECT_TRUE(notes.empty());
  // The settle is the dynamics route's, bit for bit.
  EXPECT_EQ(r.states.initial.step, reference.initial.step);
  EXPECT_EQ(r.states.initial.position, reference.initial.position);

  // The response: static (FIRE), converged, and an equilibrium.
  EXPECT_NE(r.stages[1].method, "dynamics") << r.stages[1].reason;
  EXPECT_FALSE(r.stages[1].fell_back);
  const auto [f, t] = static_residual(e);
  const Snapshot& s = r.states.final_state;
  double wall_fz = 0, weight = 0;
  for (const auto& w : s.wall_contacts) wall_fz += w.force[2];
  for (double m : s.mass) weight += m * c.protocol.gravity;
  std::printf("settled at step %lld; response by %s: residual %.2e mg, walls carry %.10g mg of %.10g mg "
              "(weight %.10g + load %g)\n",
              static_cast<long long>(r.states.initial.step), r.stages[1].method.c_str(), f, wall_fz,
              weight + c.load.force, weight, c.load.force);
  EXPECT_LT(f, c.protocol.force_tol);
  // The net forces left sum to at most n times the largest of them.
  EXPECT_NEAR(wall_fz, weight + c.load.force, static_cast<double>(s.size()) * f + 1e-9);
}

}  // namespace
