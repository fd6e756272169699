// cvd against the LAMMPS binary (29 Sep 2021, Debian's lmp): the same deck
// the `cvd lammps` writer produces is run from a temporary directory and its
// dumps are compared with cvd's own state.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <random>

#include "app/scene.hpp"
#include "dem/derived.hpp"
#include "dem/engine.hpp"
#include "dem/lammps_deck.hpp"
#include "dem/lammps_dump.hpp"
#include "dem/packing.hpp"
#include "dem/pair_kernel.hpp"
#include "dem/protocol.hpp"
#include "lammps_support.hpp"

namespace cvd::dem {
namespace {

using testing::fresh_dir;
using testing::run_lammps;

DemConfig scene(const std::string& toml) {
  return app::parse_scene_string(toml, "<test>").dem;
}

double norm(const Vec3& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }
double dist(const Vec3& a, const Vec3& b) {
  return norm({a[0] - b[0], a[1] - b[1], a[2] - b[2]});
}

// Largest |a_i - b_i| over the particles, and the largest |a_i|.
struct Diff {
  double max_diff = 0, max_norm = 0;
  double relative() const { return max_norm > 0 ? max_diff / max_norm : max_diff; }
};
Diff compare(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  Diff d;
  EXPECT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    d.max_diff = std::max(d.max_diff, dist(a[i], b[i]));
    d.max_norm = std::max(d.max_norm, norm(a[i]));
  }
  return d;
}

double wall_force_z(const Snapshot& s, int wall) {
  double f = 0;
  for (const auto& c : s.wall_contacts)
    if (c.wall == wall) f += c.force[2];
  return f;
}

// Random velocities and spins of a shaken state, the same amplitudes in
// every test: velocities up to 2 across and 0.5 along z, spins up to 20.
void shake(Particles& p, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] = 2 * u(rng);
    p.vy[i] = 2 * u(rng);
    p.vz[i] = 0.5 * u(rng);
    p.wx[i] = 20 * u(rng);
    p.wy[i] = 20 * u(rng);
    p.wz[i] = 20 * u(rng);
  }
}

// The two codes' states after `steps` steps from p: LAMMPS on the deck
// `cvd lammps` writes, run in a fresh directory `name`, and cvd's engine on
// `threads` threads. The deck's dumps come from a zero-step run (forces at
// full-step velocities), so the engine's forces are set up again at the end.
struct SteppedStates {
  Snapshot cvd, lammps;
};
void step_both(const std::string& name, const DemConfig& c, const Particles& p, std::int64_t steps,
               int threads, SteppedStates* out) {
  const auto dir = fresh_dir(name);
  LammpsDeckOptions o;
  o.kind = LammpsDeckOptions::Kind::steps;
  o.steps = steps;
  write_lammps_deck(dir, c, p, o);
  ASSERT_EQ(run_lammps(dir), 0) << "lmp failed in " << dir;
  out->lammps = read_lammps_stage(dir, "final");
  Engine e(c, p, threads);
  e.setup();
  e.run(steps);
  e.setup();
  out->cvd = e.snapshot();
}

// Particle by particle, cvd's state against LAMMPS'.
struct StateDiff {
  Diff position, velocity, force, torque;
};
StateDiff state_diff(const SteppedStates& s) {
  return {compare(s.cvd.position, s.lammps.position), compare(s.cvd.velocity, s.lammps.velocity),
          compare(s.cvd.force, s.lammps.force), compare(s.cvd.torque, s.lammps.torque)};
}

// A squeezed, shaken packing: overlaps of about 1% d with the walls and
// neighbours, random velocities and spins, low friction so that many
// contacts slide; each wall has its own friction.
TEST(LammpsCompare, ForcesAndTorquesOfOneStateIncludingSlidingAndWalls) {
  if (!testing::have_lammps()) GTEST_SKIP() << "no lmp";
  DemConfig c = scene(R"(
[box]
n = 3
layers = 3
[contact]
mu = 0.1
[walls.base]
mu = 0.2
[walls.xlo]
mu = 0.3
[walls.xhi]
mu = 0.05
[walls.ylo]
mu = 0.5
[walls.yhi]
mu = 0
)");
  Particles p = fcc_packing(c);
  for (std::size_t i = 0; i < p.size(); ++i) {
    // Expand towards the walls by 0.5% and squeeze the layers by 1%.
    p.x[i] *= 1.004;
    p.y[i] *= 1.004;
    p.z[i] = 0.495 + (p.z[i] - 0.5) * 0.99;
  }
  shake(p, 7);
  SteppedStates both;
  ASSERT_NO_FATAL_FAILURE(step_both("forces", c, p, 20, 1, &both));
  const Snapshot &s = both.cvd, &ref = both.lammps;
  int sliding = 0, wall_contacts = 0;
  for (const auto& k : s.contacts) sliding += k.sliding;
  for (const auto& k : s.wall_contacts) {
    sliding += k.sliding;
    ++wall_contacts;
  }
  EXPECT_GT(sliding, 10) << "the state should have sliding contacts";
  EXPECT_GT(wall_contacts, 20);
  const StateDiff d = state_diff(both);
  const Diff &df = d.force, &dt = d.torque;
  RecordProperty("force_relative_difference", std::to_string(df.relative()));
  RecordProperty("torque_relative_difference", std::to_string(dt.relative()));
  std::printf("forces: max |df| / max |f| = %.3g, torques: %.3g, sliding contacts %d\n",
              df.relative(), dt.relative(), sliding);
  EXPECT_LT(df.relative(), 1e-10);
  EXPECT_LT(dt.relative(), 1e-10);

  // Contact by contact: pairs and walls.
  ASSERT_EQ(s.contacts.size(), ref.contacts.size());
  double pair_diff = 0, pair_norm = 0;
  for (const auto& k : s.contacts) {
    bool found = false;
    for (const auto& r : ref.contacts) {
      const bool same = r.i == k.i && r.j == k.j, swapped = r.i == k.j && r.j == k.i;
      if (!same && !swapped) continue;
      const double sg = same ? 1 : -1;
      pair_diff = std::max(pair_diff, dist(k.force, {sg * r.force[0], sg * r.force[1],
                                                     sg * r.force[2]}));
      pair_norm = std::max(pair_norm, norm(k.force));
      found = true;
    }
    EXPECT_TRUE(found) << "pair " << k.i << " " << k.j << " not in LAMMPS' list";
  }
  EXPECT_LT(pair_diff / pair_norm, 1e-10);
  ASSERT_EQ(s.wall_contacts.size(), ref.wall_contacts.size());
  for (int w = 0; w < wall_count; ++w) {
    double wd = 0, wn = 0;
    for (const auto& k : s.wall_contacts) {
      if (k.wall != w) continue;
      for (const auto& r : ref.wall_contacts)
        if (r.wall == w && r.i == k.i) {
          wd = std::max(wd, dist(k.force, r.force));
          wn = std::max(wn, norm(k.force));
          EXPECT_LT(dist(k.point, r.point), 1e-14);
        }
    }
    EXPECT_LT(wd, 1e-10 * wn) << "wall " << wall_names[w];
  }
}

TEST(LammpsCompare, TrajectoryOf2000StepsFromTheLattice) {
  if (!testing::have_lammps()) GTEST_SKIP() << "no lmp";
  const DemConfig c = scene("[box]\nn = 4\nlayers = 6\n[contact]\nmu = 1\n");
  const Particles p = fcc_packing(c);
  SteppedStates both;
  ASSERT_NO_FATAL_FAILURE(step_both("trajectory", c, p, 2000, 2, &both));
  const Snapshot& s = both.cvd;
  const StateDiff d = state_diff(both);
  const Diff &dx = d.position, &dv = d.velocity;
  double moved = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    moved = std::max(moved, std::fabs(s.position[i][2] - p.z[i]));
  std::printf("2000 steps: max |dx| = %.3g d (largest settling displacement %.3g d), "
              "max |dv| = %.3g\n", dx.max_diff, moved, dv.max_diff);
  EXPECT_GT(moved, 1e-4);  // the packing did move under gravity
  EXPECT_LT(dx.max_diff, 1e-9 * c.particle.diameter);
}

// The whole protocol in both codes on small boxes, with tolerances loose
// enough to finish in seconds; both stop at the same check.
void compare_protocol(const std::string& name, const std::string& toml, int ranks, int threads) {
  const DemConfig c = scene(toml);
  const Particles p = fcc_packing(c);
  const auto loaded = loaded_particles(c.box, c.load.particles);
  const auto dir = fresh_dir(name);
  LammpsDeckOptions o;
  o.loaded = loaded;
  write_lammps_deck(dir, c, p, o);
  ASSERT_EQ(run_lammps(dir, ranks), 0) << "lmp failed in " << dir;
  const Snapshot ref0 = read_lammps_stage(dir, "initial"), ref1 = read_lammps_stage(dir, "final");

  Engine e(c, p, threads);
  const ProtocolResult r = run_protocol(e, c, loaded, {});
  EXPECT_EQ(r.initial.step, ref0.step);
  EXPECT_EQ(r.final_state.step, ref1.step);
  const double d = c.particle.diameter;
  const Diff x0 = compare(r.initial.position, ref0.position);
  const Diff x1 = compare(r.final_state.position, ref1.position);
  const double b0 = wall_force_z(r.initial, 0), b0_ref = wall_force_z(ref0, 0);
  const double b1 = wall_force_z(r.final_state, 0), b1_ref = wall_force_z(ref1, 0);
  std::printf("%s: settled at step %lld, relaxed at %lld; |dx| %.3g d and %.3g d; base force "
              "%.12g vs %.12g (rel %.3g), %.12g vs %.12g (rel %.3g)\n",
              name.c_str(), static_cast<long long>(r.initial.step),
              static_cast<long long>(r.final_state.step), x0.max_diff, x1.max_diff, b0, b0_ref,
              std::fabs(b0 - b0_ref) / b0_ref, b1, b1_ref, std::fabs(b1 - b1_ref) / b1_ref);
  EXPECT_LT(x0.max_diff, 1e-8 * d);
  EXPECT_LT(x1.max_diff, 1e-8 * d);
  EXPECT_LT(std::fabs(b0 - b0_ref), 1e-8 * std::fabs(b0_ref));
  EXPECT_LT(std::fabs(b1 - b1_ref), 1e-8 * std::fabs(b1_ref));
}

// A small box under a load with tolerances loose enough to finish in
// seconds; `box_keys` adds to [box], mu is the particles' friction.
std::string small_protocol(const std::string& box_keys, double mu) {
  return fmt::format(R"(
[box]
n = 3
layers = 4
{}[load]
force = 5
[contact]
mu = {}
[dem]
settle_ke_tol = 1e-10
relax_ke_tol = 1e-10
force_tol = 1e-3
check_every = 500
max_steps = 100000
)",
                     box_keys, mu);
}

TEST(LammpsCompare, SettledAndRelaxedStatesFrictional) {
  if (!testing::have_lammps()) GTEST_SKIP() << "no lmp";
  compare_protocol("mu1", small_protocol("", 1), 1, 2);
}

TEST(LammpsCompare, SettledAndRelaxedStatesFrictionlessUnderMpirun) {
  if (!testing::have_lammps()) GTEST_SKIP() << "no lmp";
  compare_protocol("mu0", small_protocol("", 0), 2, 1);
}

// Vacancies: `cvd lammps` writes the packing's atoms (per-atom data), so
// LAMMPS starts from the same sites with the same ones empty and both codes
// settle and relax the defective array alike.
TEST(LammpsCompare, SettledAndRelaxedStatesWithVacancies) {
  if (!testing::have_lammps()) GTEST_SKIP() << "no lmp";
  const std::string toml = small_protocol("vacancy_fraction = 0.1\nvacancy_seed = 3\n", 0.5);
  ASSERT_EQ(fcc_packing(scene(toml)).size(), 72u - 7u);  // round(0.1 x 72) sites empty
  compare_protocol("vacancies", toml, 2, 2);
}

// Spread sizes: `cvd lammps` writes each atom's diameter (data file) and
// mass (atomfile), so LAMMPS integrates the same unequal spheres. The
// packings must really be polydisperse, so that cvd takes its per-particle
// (not its uniform) kernels.
std::string polydisperse_scene(const char* law, double mu) {
  return fmt::format("[box]\nn = 3\nlayers = 4\nsize_spread = 0.05\nsize_distribution = \"{}\"\nsize_seed = 5\n"
                     "[contact]\nmu = {}\n",
                     law, mu);
}

// The fall of the expanded polydisperse lattice onto the base and into its
// gaps, step for step in both codes: over 6000 steps (the first collisions
// between unequal spheres and with the base) they agree bit for bit or to
// 1e-15 d. Later the two drift apart as any two disordered trajectories do
// (measured on this box at mu = 0.5: 3e-12 d at 8000 steps, 1.5e-5 d at
// 12000): the two codes sum a sphere's forces in different orders, and once
// a contact opens or slips a step earlier in one of them the round-off is
// amplified (docs/model.md §9 traces the first differing step), so the
// whole settle of a disordered packing is no round-off comparison; the
// squeezed state below checks the unequal contacts' forces in bulk.
void compare_polydisperse_fall(const char* law, double mu) {
  const DemConfig c = scene(polydisperse_scene(law, mu));
  const Particles p = fcc_packing(c);
  ASSERT_FALSE(uniform_spheres(p));
  const std::int64_t steps = 6000;
  SteppedStates both;
  ASSERT_NO_FATAL_FAILURE(step_both(std::string("poly_fall_") + law, c, p, steps, 2, &both));
  const Snapshot& s = both.cvd;
  const StateDiff d = state_diff(both);
  const Diff &dx = d.position, &dv = d.velocity, &df = d.force, &dt = d.torque;
  double fell = 0;
  for (std::size_t i = 0; i < p.size(); ++i) fell = std::max(fell, p.z[i] - s.position[i][2]);
  std::printf("%s, mu %g: %lld steps, largest fall %.3g d, %zu pair and %zu wall contacts; |dx| %.3g d, |dv| %.3g, "
              "force %.3g, torque %.3g (relative)\n",
              law, mu, static_cast<long long>(steps), fell, s.contacts.size(), s.wall_contacts.size(), dx.max_diff, dv.max_diff,
              df.relative(), dt.relative());
  EXPECT_GT(fell, 0.3);
  EXPECT_GT(s.wall_contacts.size(), 2u);
  EXPECT_GT(s.contacts.size(), 2u);
  EXPECT_LT(dx.max_diff, 1e-13 * c.particle.diameter);
  EXPECT_LT(df.relative(), 1e-10);
  if (mu > 0) {  // without friction there are no torques to compare
    EXPECT_LT(dt.relative(), 1e-10);
  }
}

TEST(LammpsCompare, PolydisperseFallFrictionless) {
  if (!testing::have_lammps()) GTEST_SKIP() << "no lmp";
  compare_polydisperse_fall("gaussian", 0);
}

TEST(LammpsCompare, PolydisperseFallFrictional) {
  if (!testing::have_lammps()) GTEST_SKIP() << "no lmp";
  compare_polydisperse_fall("uniform", 0.5);
}

// A squeezed, shaken polydisperse packing: the sites brought to 1.01 d
// apart, so that unequal spheres overlap each other and the base by up to a
// few per cent of d, with random velocities and spins; 20 steps in both
// codes, then forces and torques particle by particle.
void compare_polydisperse_squeeze(const char* law, double mu) {
  const DemConfig c = scene(polydisperse_scene(law, mu));
  Particles p = fcc_packing(c);
  ASSERT_FALSE(uniform_spheres(p));
  const double f = 1.01 / site_diameter(c.particle);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.x[i] *= f;
    p.y[i] *= f;
    p.z[i] *= f;
  }
  shake(p, 11);
  SteppedStates both;
  ASSERT_NO_FATAL_FAILURE(step_both(std::string("poly_squeeze_") + law, c, p, 20, 2, &both));
  const Snapshot& s = both.cvd;
  int sliding = 0;
  for (const auto& k : s.contacts) sliding += k.sliding;
  const StateDiff d = state_diff(both);
  const Diff &dx = d.position, &df = d.force, &dt = d.torque;
  std::printf("%s, mu %g, squeezed: %zu pair contacts (%d sliding), %zu wall contacts; |dx| %.3g d, force %.3g, "
              "torque %.3g (relative)\n",
              law, mu, s.contacts.size(), sliding, s.wall_contacts.size(), dx.max_diff, df.relative(), dt.relative());
  EXPECT_GT(s.contacts.size(), p.size());
  EXPECT_GT(s.wall_contacts.size(), 5u);
  EXPECT_LT(dx.max_diff, 1e-13 * c.particle.diameter);
  EXPECT_LT(df.relative(), 1e-10);
  if (mu > 0) {
    EXPECT_GT(sliding, 3) << "the state should have sliding contacts";
    EXPECT_LT(dt.relative(), 1e-10);
  }
}

TEST(LammpsCompare, PolydisperseSqueezedStateFrictionless) {
  if (!testing::have_lammps()) GTEST_SKIP() << "no lmp";
  compare_polydisperse_squeeze("uniform", 0);
}

TEST(LammpsCompare, PolydisperseSqueezedStateFrictional) {
  if (!testing::have_lammps()) GTEST_SKIP() << "no lmp";
  compare_polydisperse_squeeze("gaussian", 0.1);
}

}  // namespace
}  // namespace cvd::dem
