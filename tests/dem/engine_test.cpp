// The engine against closed forms and itself: free fall, restitution of one
// collision, force balance at rest, determinism, history across rebuilds.
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "app/scene.hpp"
#include "dem/derived.hpp"
#include "dem/engine.hpp"
#include "dem/integrator.hpp"
#include "dem/packing.hpp"
#include "dem/protocol.hpp"

namespace cvd::dem {
namespace {

DemConfig scene(const std::string& toml) { return app::parse_scene_string(toml, "<test>").dem; }

Particles single(double z, double vz) {
  Particles p;
  p.resize(1);
  p.z[0] = z;
  p.vz[0] = vz;
  p.radius[0] = 0.5;
  p.mass[0] = 1;
  return p;
}

TEST(Engine, FreeFallIsExactUnderVelocityVerlet) {
  const DemConfig c = scene("[box]\nn = 2\nlayers = 1\n");
  Engine e(c, single(5.0, 0.0), 1);
  e.setup();
  const int n = 1000;
  e.run(n);
  const double t = n * c.protocol.dt;
  EXPECT_NEAR(e.particles().z[0], 5.0 - 0.5 * t * t, 1e-12);
  EXPECT_NEAR(e.particles().vz[0], -t, 1e-12);
}

TEST(Engine, WallCollisionRestitutionMatchesTheDampedOscillator) {
  // No gravity: a sphere hits the base at speed 1 and leaves at e_wall.
  DemConfig c = scene("[box]\nn = 2\nlayers = 1\n[dem]\ngravity = 0\nsteps_per_collision = 2000\n");
  Engine e(c, single(0.51, -1.0), 1);
  e.setup();
  while (e.particles().z[0] < 0.52) e.step();
  const auto d = derive(c);
  EXPECT_NEAR(e.particles().vz[0], d.e_wall, 2e-3);
}

TEST(Engine, SameThreadCountGivesTheSameBitsEveryRun) {
  const DemConfig c = scene("[box]\nn = 4\nlayers = 5\n");
  auto run = [&](int threads) {
    Engine e(c, fcc_packing(c), threads);
    e.setup();
    e.run(600);
    return e.particles();
  };
  const Particles a = run(2), b = run(2);
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.x[i], b.x[i]);
    ASSERT_EQ(a.z[i], b.z[i]);
    ASSERT_EQ(a.wx[i], b.wx[i]);
  }
  // One thread and two differ only by the order of summation.
  const Particles s = run(1);
  double dmax = 0;
  for (std::size_t i = 0; i < a.size(); ++i) dmax = std::max(dmax, std::fabs(a.z[i] - s.z[i]));
  EXPECT_LT(dmax, 1e-12);
}

// A sheared frictional 3x3x4 box with a tiny skin: many list rebuilds, and
// sliding contacts (which amplify any round-off difference). drop: leave
// out the last particles (144 is a multiple of the kernel's 8 lanes; 141
// leaves a partly filled last block).
Particles sheared_packing(const DemConfig& c, std::size_t drop = 0) {
  Particles all = fcc_packing(c);
  for (std::size_t i = 0; i < all.size(); ++i) all.vx[i] = 0.2 * std::sin(3.0 * all.z[i]);
  Particles p;
  p.resize(all.size() - drop);
  for (auto [to, from] : {std::pair{&p.x, &all.x}, {&p.y, &all.y}, {&p.z, &all.z}, {&p.vx, &all.vx},
                          {&p.radius, &all.radius}, {&p.mass, &all.mass}})
    std::copy(from->begin(), from->begin() + static_cast<std::ptrdiff_t>(p.size()), to->begin());
  return p;
}

// Every compiled kernel route, each its own test: a route this build or
// CPU cannot run is reported skipped (with the reason), never passed.
class KernelRouteTest : public testing::TestWithParam<KernelRoute> {
 protected:
  void SetUp() override {
    if (!kernel_route_available(GetParam()))
      GTEST_SKIP() << "route " << kernel_route_name(GetParam())
                   << " not built or not supported by this CPU: not run";
    std::printf("[ route    ] %s: run\n", kernel_route_name(GetParam()));
  }
};

TEST_P(KernelRouteTest, GivesThePortableBitsOnEveryThreadCount) {
  // Each particle's force is summed in one order whatever the thread count
  // (own pairs, then its neighbours' shares in list order), and the kernel's
  // variants differ only in instruction set (no FMA contraction, IEEE sqrt
  // and division): every combination must give the bits of the portable
  // route on one thread. With 3 and 4 threads on 36 particles per layer a
  // thread's pairs reach past its neighbour's range.
  const KernelRoute route = GetParam();
  DemConfig c = scene("[box]\nn = 3\nlayers = 4\n[contact]\nmu = 0.5\n");
  c.protocol.skin = 0.002;
  int checked = 0;
  for (std::size_t drop : {0, 3}) {
    auto run = [&](int threads, KernelRoute r) {
      Engine e(c, sheared_packing(c, drop), threads);
      e.set_kernel_route(r);
      EXPECT_EQ(e.kernel_route(), r);
      e.setup();
      e.run(1500);
      EXPECT_GT(e.neighbours().builds(), 5);
      return e.particles();
    };
    const Particles ref = run(1, KernelRoute::portable);
    for (int threads : {1, 2, 3, 4}) {
      const Particles a = run(threads, route);
      const std::string what = std::string(kernel_route_name(route)) + ", " + std::to_string(threads) +
                               " threads, " + std::to_string(a.size()) + " particles";
      for (std::size_t i = 0; i < ref.size(); ++i) {
        ASSERT_EQ(a.x[i], ref.x[i]) << what;
        ASSERT_EQ(a.z[i], ref.z[i]) << what;
        ASSERT_EQ(a.wy[i], ref.wy[i]) << what;
        ASSERT_EQ(a.fx[i], ref.fx[i]) << what;
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, 8);
}

TEST_P(KernelRouteTest, StepsAsTheScalarLawDoes) {
  // The time step against velocity Verlet written out here with the serial
  // half-list path (law::evaluate contact by contact), on unequal spheres
  // (the kernel gathers radii and masses then), sliding, with rebuilds, and a
  // partly filled last block.
  DemConfig c = scene("[box]\nn = 3\nlayers = 4\n[contact]\nmu = 0.5\n");
  c.protocol.skin = 0.002;
  Particles start = sheared_packing(c, 3);
  for (std::size_t i = 0; i < start.size(); i += 3) {
    start.radius[i] *= 0.98;
    start.mass[i] *= 0.98 * 0.98 * 0.98;
  }
  const int steps = 800;
  Engine e(c, start, 2);
  e.set_kernel_route(GetParam());
  e.setup();
  e.run(steps);

  Particles p = start;
  const ForceField ff = make_force_field(c, c.protocol.dt);
  NeighbourList nl(c.protocol.skin, 1);
  nl.build(p, ff.planes);
  ForceScratch scratch;
  compute_forces(p, nl, ff, false, scratch);
  for (int s = 0; s < steps; ++s) {
    initial_integrate(p, c.protocol.dt, 1);
    if (nl.needs_rebuild(p)) nl.build(p, ff.planes);
    compute_forces(p, nl, ff, true, scratch);
    final_integrate(p, c.protocol.dt, 1);
  }
  EXPECT_GT(nl.builds(), 3);
  EXPECT_EQ(nl.builds(), e.neighbours().builds());
  double dx = 0, dw = 0, df = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    dx = std::max({dx, std::fabs(p.x[i] - e.particles().x[i]), std::fabs(p.z[i] - e.particles().z[i])});
    dw = std::max(dw, std::fabs(p.wy[i] - e.particles().wy[i]));
    df = std::max(df, std::fabs(p.fz[i] - e.particles().fz[i]));
  }
  // Only the order of summation differs.
  std::printf("%s kernel against the scalar law after %d steps: position %.2g, spin %.2g, force %.2g\n",
              kernel_route_name(GetParam()), steps, dx, dw, df);
  EXPECT_LT(dx, 1e-12);
  EXPECT_LT(dw, 1e-9);
  EXPECT_LT(df, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Engine, KernelRouteTest,
                         testing::Values(KernelRoute::portable, KernelRoute::avx2, KernelRoute::avx512),
                         [](const testing::TestParamInfo<KernelRoute>& route_info) {
                           return std::string(kernel_route_name(route_info.param));
                         });

TEST(Engine, ChangingTheThreadCountBetweenRunsGivesTheSameBits) {
  // What the speed-chosen thread count does: runs of one engine on 2, 1, 3
  // and again 2 threads, and a speed-chosen stretch, against one
  // uninterrupted run on one thread.
  DemConfig c = scene("[box]\nn = 3\nlayers = 4\n[contact]\nmu = 0.5\n");
  c.protocol.skin = 0.002;
  Engine whole(c, sheared_packing(c), 1);
  whole.setup();
  whole.run(2000);
  Engine parts(c, sheared_packing(c), 2);
  parts.setup();
  for (int threads : {2, 1, 3, 0}) {
    parts.set_threads(threads);
    parts.run(500);
  }
  EXPECT_GT(parts.neighbours().builds(), 5);
  const Particles& a = whole.particles();
  const Particles& b = parts.particles();
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.x[i], b.x[i]);
    ASSERT_EQ(a.z[i], b.z[i]);
    ASSERT_EQ(a.wy[i], b.wy[i]);
    ASSERT_EQ(a.fx[i], b.fx[i]);
  }
}

TEST(Engine, ReadingTheListsBetweenRunsChangesNothing) {
  // The kernel keeps its own copy of the histories; every access to the
  // lists between runs (snapshot, state, a non-const neighbours()) copies
  // them back and forth. Stopping and reading must give the same bits as
  // one uninterrupted run.
  DemConfig c = scene("[box]\nn = 3\nlayers = 4\n[contact]\nmu = 0.5\n");
  c.protocol.skin = 0.002;
  Engine whole(c, sheared_packing(c), 2);
  whole.setup();
  whole.run(900);
  Engine parts(c, sheared_packing(c), 2);
  parts.setup();
  for (int k = 0; k < 3; ++k) {
    parts.run(300);
    const Snapshot s = parts.snapshot();
    EXPECT_FALSE(s.contacts.empty());
    NeighbourList::State st = parts.neighbours().state();
    parts.neighbours().restore(std::move(st));
  }
  const Particles& a = whole.particles();
  const Particles& b = parts.particles();
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.x[i], b.x[i]);
    ASSERT_EQ(a.wz[i], b.wz[i]);
  }
  EXPECT_EQ(whole.neighbours().pairs().shear, parts.neighbours().pairs().shear);
}

TEST(Engine, HistorySurvivesNeighbourListRebuilds) {
  // A sheared, frictional packing with a tiny skin rebuilds often; with the
  // history carried over, the trajectory equals the one with a wide skin.
  auto run = [](double skin) {
    DemConfig c = scene("[box]\nn = 3\nlayers = 4\n[contact]\nmu = 0.5\n");
    c.protocol.skin = skin;
    Particles p = fcc_packing(c);
    for (std::size_t i = 0; i < p.size(); ++i) p.vx[i] = 0.2 * std::sin(3.0 * p.z[i]);
    Engine e(c, p, 1);
    e.setup();
    e.run(3000);
    return std::make_pair(e.particles(), e.neighbours().builds());
  };
  const auto [wide, wide_builds] = run(0.3);
  const auto [tight, tight_builds] = run(0.002);
  EXPECT_GT(tight_builds, wide_builds + 5);
  double dmax = 0;
  for (std::size_t i = 0; i < wide.size(); ++i)
    dmax = std::max(dmax, std::fabs(wide.x[i] - tight.x[i]) + std::fabs(wide.wy[i] - tight.wy[i]));
  EXPECT_LT(dmax, 1e-12);
}

TEST(Engine, WallForcesBalanceTheWeightAndTheLoadAtRest) {
  const DemConfig c = scene(R"(
[box]
n = 3
layers = 3
[load]
force = 3
[dem]
settle_ke_tol = 1e-18
relax_ke_tol = 1e-18
force_tol = 1e-9
check_every = 500
)");
  Engine e(c, fcc_packing(c), 1);
  const auto loaded = loaded_particles(c.box, c.load.particles);
  const ProtocolResult r = run_protocol(e, c, loaded, {});
  auto vertical = [](const Snapshot& s) {
    double f = 0;
    for (const auto& k : s.wall_contacts) f += k.force[2];
    return f;
  };
  const double weight = static_cast<double>(e.particles().size()) * c.particle.mass * c.protocol.gravity;
  std::printf("walls carry %.15g (weight %.15g) settled, %.15g loaded (+%.3g)\n",
              vertical(r.initial), weight, vertical(r.final_state), c.load.force);
  EXPECT_NEAR(vertical(r.initial), weight, 1e-9 * weight);
  EXPECT_NEAR(vertical(r.final_state), weight + c.load.force, 1e-9 * (weight + c.load.force));
}

TEST(Engine, BlowUpIsDetectedAndExplained) {
  // A time step far above the bound (set directly, bypassing the scene check).
  DemConfig c = scene("[box]\nn = 3\nlayers = 3\n");
  c.protocol.dt = 0.02;
  Engine e(c, fcc_packing(c), 1);
  EXPECT_THROW(run_protocol(e, c, {}, {}), SimulationFailure);
}

TEST(Engine, FailureInsideTheParallelStepsLeavesAsAnException) {
  // A particle flung 1e12 d per unit time: the list rebuild inside the
  // threaded steps finds it far outside any box and fails; the failure must
  // come out of run() (it used to end the program from the parallel region).
  const DemConfig c = scene("[box]\nn = 2\nlayers = 1\n");
  Particles p;
  p.resize(2);  // zeroes every field
  for (int i = 0; i < 2; ++i) {
    p.x[i] = 2.0 * i;
    p.z[i] = 0.5;
    p.radius[i] = 0.5;
    p.mass[i] = 1;
  }
  p.vx[1] = 1e12;
  Engine e(c, p, 2);
  e.setup();
  try {
    e.run(5);
    ADD_FAILURE() << "no failure";
  } catch (const SimulationFailure& f) {
    EXPECT_NE(std::string(f.what()).find("blew up"), std::string::npos) << f.what();
  }
}

}  // namespace
}  // namespace cvd::dem

namespace cvd::dem {
namespace {

TEST(Engine, LargestReferenceBoxFitsInOneGiB) {
  // 70 x 70 lattice constants, 14 layers: 137200 particles.
  const DemConfig c = scene("[box]\nn = 70\nlayers = 14\n");
  Engine e(c, fcc_packing(c), 1);
  e.setup();
  e.run(2);
  EXPECT_EQ(e.particles().size(), 137200u);
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  const double mib = static_cast<double>(ru.ru_maxrss) / 1024.0;  // whole test process
  std::printf("peak memory of the test process with the 70 x 70 box: %.1f MiB\n", mib);
  EXPECT_LT(mib, 1024.0);
}

}  // namespace
}  // namespace cvd::dem
