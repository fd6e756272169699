// A polydisperse packing settling in cvd and in LAMMPS (29 Sep 2021,
// Debian's lmp) from the same `cvd lammps` deck: where and why the two
// trajectories part (docs/model.md §9, agreement with LAMMPS).
//
// Both codes evaluate every contact with the same operations, so each
// contact's force is the same bits; what differs is the order in which a
// particle's contact forces are added. cvd sums a particle's own half-list
// pairs in a register and adds its shares of lower-numbered particles'
// pairs afterwards (dem/pair_kernel.hpp); LAMMPS adds each pair into f[i]
// and f[j] as its binned neighbour list reaches it. Two terms add alike in
// any order, so the trajectories are the same bits until some particle
// touches three others; from then on they differ in the last bit, and in a
// disordered packing, whose settle rearranges contacts, that difference
// grows by about a factor e every 250 to 350 steps.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "app/scene.hpp"
#include "dem/contact_law.hpp"
#include "dem/engine.hpp"
#include "dem/forces.hpp"
#include "dem/integrator.hpp"
#include "dem/lammps_deck.hpp"
#include "dem/lammps_dump.hpp"
#include "dem/packing.hpp"
#include "dem/pair_kernel.hpp"
#include "lammps_support.hpp"

namespace cvd::dem {
namespace {

using testing::fresh_dir;
using testing::run_lammps;

DemConfig polydisperse(const char* law, double mu) {
  const std::string toml = fmt::format(
      "[box]\nn = 3\nlayers = 4\nsize_spread = 0.05\nsize_distribution = \"{}\"\nsize_seed = 5\n"
      "[contact]\nmu = {}\n",
      law, mu);
  return app::parse_scene_string(toml, "<test>").dem;
}

// Touching pair contacts of each particle at the current positions, by the
// contact test both codes use (docs/model.md §3: r < R_i + R_j).
std::vector<int> pair_contacts(const Particles& p) {
  std::vector<int> count(p.size(), 0);
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j)
      if (law::touches((p.x[i] - p.x[j]) * (p.x[i] - p.x[j]) + (p.y[i] - p.y[j]) * (p.y[i] - p.y[j]) +
                           (p.z[i] - p.z[j]) * (p.z[i] - p.z[j]),
                       p.radius[i] + p.radius[j]))
        ++count[i], ++count[j];
  return count;
}

// The per-particle quantities both codes dump, in the deck's column names.
const char* const columns[15] = {"x",      "y",      "z",      "vx",  "vy",  "vz",  "omegax", "omegay",
                                 "omegaz", "fx",     "fy",     "fz",  "tqx", "tqy", "tqz"};

std::array<double, 15> row_of(const Particles& p, std::size_t i) {
  return {p.x[i], p.y[i], p.z[i], p.vx[i], p.vy[i], p.vz[i], p.wx[i], p.wy[i], p.wz[i],
          p.fx[i], p.fy[i], p.fz[i], p.tx[i], p.ty[i], p.tz[i]};
}

// A `cvd lammps` deck of `steps` steps that also dumps every particle's
// state, forces and torques of the step (before the deck's closing zero-step
// run recomputes them) every `every` steps from step `from` on, one file per
// step (PREFIX.STEP.dump).
void write_deck_with_dumps(const std::string& dir, const DemConfig& c, const Particles& p,
                           std::int64_t steps, std::int64_t every, std::int64_t from,
                           const std::string& prefix) {
  LammpsDeckOptions o;
  o.kind = LammpsDeckOptions::Kind::steps;
  o.steps = steps;
  write_lammps_deck(dir, c, p, o);
  std::ifstream in(dir + "/" + lammps_input_name);
  std::string deck((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string dump = fmt::format("dump trajectory all custom {} {}.*.dump id", every, prefix);
  for (const char* col : columns) dump += std::string(" ") + col;
  dump += fmt::format("\ndump_modify trajectory format float %.17g sort id delay {}\n", from);
  const std::string run = fmt::format("run {}\n", steps);
  const auto pos = deck.find(run);
  ASSERT_NE(pos, std::string::npos);
  deck.insert(pos, dump);
  std::ofstream(dir + "/" + lammps_input_name) << deck;
}

// cvd's states after each of the given steps (ascending), from the lattice.
std::vector<Particles> cvd_states(const DemConfig& c, const Particles& p0,
                                  const std::vector<std::int64_t>& steps) {
  Engine e(c, p0, 1);
  e.setup();
  std::vector<Particles> out;
  std::int64_t done = 0;
  for (std::int64_t s : steps) {
    e.run(s - done);
    done = s;
    out.push_back(e.particles());
  }
  return out;
}

struct Difference {
  double position = 0;      // largest |x_cvd - x_lammps| component [d]
  double force_relative = 0;  // largest |f_cvd - f_lammps| over the largest |f|
  int differing = 0;        // particles with some quantity not the same bits
  int differing_with_fewer_than_three = 0;
  std::string first;  // the first quantity that differs: "id column cvd lammps"
  std::vector<int> particles;                        // indices of those that differ
  std::vector<std::array<double, 3>> lammps_force;   // LAMMPS' force on each of them
};

Difference compare(const Particles& p, const DumpTable& t, const std::vector<int>& contacts) {
  Difference d;
  EXPECT_EQ(t.rows.size(), p.size());
  double fmax = 0, dfmax = 0;
  for (std::size_t r = 0; r < std::min(t.rows.size(), p.size()); ++r) {
    const std::size_t i = static_cast<std::size_t>(t.rows[r][t.col("id")]) - 1;
    const auto mine = row_of(p, i);
    bool same = true;
    for (int q = 0; q < 15; ++q) {
      const double theirs = t.rows[r][t.col(columns[q])];
      if (mine[q] != theirs && d.first.empty())
        d.first = fmt::format("particle {} {}: cvd {:.17g}, LAMMPS {:.17g}", i + 1, columns[q],
                              mine[q], theirs);
      same = same && mine[q] == theirs;
      if (q < 3) d.position = std::max(d.position, std::fabs(mine[q] - theirs));
      if (q >= 9 && q < 12) {
        fmax = std::max(fmax, std::fabs(theirs));
        dfmax = std::max(dfmax, std::fabs(mine[q] - theirs));
      }
    }
    if (!same) {
      ++d.differing;
      d.particles.push_back(static_cast<int>(i));
      d.lammps_force.push_back({t.rows[r][t.col("fx")], t.rows[r][t.col("fy")], t.rows[r][t.col("fz")]});
      if (contacts[i] < 3) ++d.differing_with_fewer_than_three;
    }
  }
  d.force_relative = fmax > 0 ? dfmax / fmax : dfmax;
  return d;
}

// Particle k's force in the force call of step `step`, rebuilt from its
// contact forces (law::pair_contact on cvd's state after that step's drift,
// each the same bits in both codes) summed in cvd's order (its own pairs
// with higher-numbered particles ascending, then its shares of the pairs of
// lower-numbered ones, dem/pair_kernel.hpp), and in every order of the same
// terms; each sum then takes the walls and gravity as both codes add them.
struct ForceSums {
  std::array<double, 3> cvd_order{};
  std::vector<std::array<double, 3>> every_order;
  int terms = 0;
};

ForceSums force_in_every_order(const DemConfig& c, const Particles& p0, std::int64_t step, int k) {
  Engine e(c, p0, 1);
  e.setup();
  e.run(step - 1);
  const ForceField ff = e.force_field();
  Particles q = e.particles();
  NeighbourList nl = e.neighbours();
  initial_integrate(q, e.dt(), 1);
  if (nl.needs_rebuild(q)) nl.build(q, ff.planes);
  std::vector<std::array<double, 3>> terms;  // own pairs, then shares: cvd's order
  std::vector<std::array<double, 3>> shares;
  const PairList& pl = nl.pairs();
  for (int i = 0; i < static_cast<int>(q.size()); ++i)
    for (int n = pl.offset[i]; n < pl.offset[i + 1]; ++n) {
      const int j = pl.j[n];
      if (i != k && j != k) continue;
      law::Vec s{pl.shear[3 * n], pl.shear[3 * n + 1], pl.shear[3 * n + 2]};
      const law::Result r = law::pair_contact<law::Scalar, true>(
          ff.pair, q.x[i] - q.x[j], q.y[i] - q.y[j], q.z[i] - q.z[j], q.radius[i], q.radius[j],
          law::effective_mass(q.mass[i], q.mass[j]),
          {q.vx[i] - q.vx[j], q.vy[i] - q.vy[j], q.vz[i] - q.vz[j]}, {q.wx[i], q.wy[i], q.wz[i]},
          {q.wx[j], q.wy[j], q.wz[j]}, s);
      if (!r.touching) continue;
      if (i == k) terms.push_back({r.fx, r.fy, r.fz});
      else shares.push_back({-r.fx, -r.fy, -r.fz});  // f - F is f + (-F), exactly
    }
  terms.insert(terms.end(), shares.begin(), shares.end());
  auto total = [&](const std::vector<int>& order) {
    Particles r = q;
    NeighbourList walls = nl;
    double f[3] = {0, 0, 0};
    for (int t : order)
      for (int a = 0; a < 3; ++a) f[a] += terms[static_cast<std::size_t>(t)][a];
    r.fx[k] = f[0], r.fy[k] = f[1], r.fz[k] = f[2];
    body_forces(r, walls, ff, true, k);
    return std::array<double, 3>{r.fx[k], r.fy[k], r.fz[k]};
  };
  ForceSums sums;
  sums.terms = static_cast<int>(terms.size());
  std::vector<int> order(terms.size());
  for (std::size_t t = 0; t < order.size(); ++t) order[t] = static_cast<int>(t);
  sums.cvd_order = total(order);
  do sums.every_order.push_back(total(order));
  while (std::next_permutation(order.begin(), order.end()));
  return sums;
}

// The fall and settle of the expanded polydisperse lattice, H steps in
// both codes:
//  - no particle touches three others during the fall, and the two
//    trajectories are the same bits (positions, velocities, spins, forces,
//    torques of every particle) at least until one does (checked every 50
//    steps up to then, every step after);
//  - at the first step where they differ, only particles touching three or
//    more others differ, by a few units in the last place of their forces,
//    LAMMPS' force on each is its contact forces (the same bits in both
//    codes) summed in another order than cvd's, and the positions are still
//    the same bits (the step's drift used the previous step's forces): the
//    order of the sum, not a formula;
//  - over the H steps they agree within the tolerance of the monodisperse
//    settles (1e-8 d).
void compare_settle(const char* law, double mu, std::int64_t horizon) {
  const DemConfig c = polydisperse(law, mu);
  const Particles p0 = fcc_packing(c);
  ASSERT_FALSE(uniform_spheres(p0));
  const double d = c.particle.diameter;

  // The first step at which some particle touches three others.
  std::int64_t three = 0;
  {
    Engine e(c, p0, 1);
    e.setup();
    for (std::int64_t s = 1; s <= horizon && three == 0; ++s) {
      e.run(1);
      const auto k = pair_contacts(e.particles());
      if (*std::max_element(k.begin(), k.end()) >= 3) three = s;
    }
  }
  ASSERT_GT(three, 1000) << "no particle should touch three others while the lattice falls";

  // Every 50 steps over the horizon: the first frame that differs.
  const std::int64_t coarse = 50;
  const auto dir = fresh_dir(std::string("poly_settle_") + law);
  write_deck_with_dumps(dir, c, p0, horizon, coarse, coarse, "coarse");
  ASSERT_EQ(run_lammps(dir), 0) << "lmp failed in " << dir;
  std::vector<std::int64_t> frames;
  for (std::int64_t s = coarse; s <= horizon; s += coarse) frames.push_back(s);
  const auto mine = cvd_states(c, p0, frames);
  std::int64_t first_frame = 0;
  double drift = 0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const DumpTable t = read_lammps_dump(fmt::format("{}/coarse.{}.dump", dir, frames[k]));
    ASSERT_EQ(t.timestep, frames[k]);
    const Difference df = compare(mine[k], t, pair_contacts(mine[k]));
    if (df.differing > 0 && first_frame == 0) first_frame = frames[k];
    drift = std::max(drift, df.position);
  }
  ASSERT_GT(first_frame, 0) << "the trajectories should part within " << horizon << " steps";
  EXPECT_GE(first_frame, three);

  // Step by step from the first particle touching three others (before it
  // every sum has at most two terms) to that frame: the first step that differs.
  const auto fine_dir = fresh_dir(std::string("poly_settle_fine_") + law);
  write_deck_with_dumps(fine_dir, c, p0, first_frame, 1, three, "fine");
  ASSERT_EQ(run_lammps(fine_dir), 0) << "lmp failed in " << fine_dir;
  std::vector<std::int64_t> steps;
  for (std::int64_t s = three; s <= first_frame; ++s) steps.push_back(s);
  const auto fine = cvd_states(c, p0, steps);
  std::int64_t first = 0;
  for (std::size_t k = 0; k < steps.size() && first == 0; ++k) {
    const DumpTable t = read_lammps_dump(fmt::format("{}/fine.{}.dump", fine_dir, steps[k]));
    ASSERT_EQ(t.timestep, steps[k]);
    const auto contacts = pair_contacts(fine[k]);
    const Difference df = compare(fine[k], t, contacts);
    if (df.differing == 0) continue;
    first = steps[k];
    int most = 0;
    for (std::size_t i = 0; i < contacts.size(); ++i)
      if (contacts[i] >= 3) ++most;
    std::printf("%s, mu %g: first particle touching three others at step %lld; first step that "
                "differs %lld: %d particles (%d touching fewer than three; %d touch three or more), "
                "forces by %.3g relative, positions by %.3g d; %s\n",
                law, mu, static_cast<long long>(three), static_cast<long long>(first),
                df.differing, df.differing_with_fewer_than_three, most, df.force_relative,
                df.position, df.first.c_str());
    EXPECT_EQ(df.differing_with_fewer_than_three, 0);
    EXPECT_EQ(df.position, 0.0);
    EXPECT_LT(df.force_relative, 1e-15);
    // The same contact forces in another order give LAMMPS' force.
    for (std::size_t n = 0; n < df.particles.size(); ++n) {
      const int i = df.particles[n];
      const ForceSums sums = force_in_every_order(c, p0, first, i);
      const std::array<double, 3> cvd{fine[k].fx[i], fine[k].fy[i], fine[k].fz[i]};
      EXPECT_EQ(sums.cvd_order, cvd) << "particle " << i + 1 << ": cvd's force rebuilt from its terms";
      const bool found = std::find(sums.every_order.begin(), sums.every_order.end(),
                                   df.lammps_force[n]) != sums.every_order.end();
      std::printf("  particle %d: %d contact terms; LAMMPS' force is %s of their %zu orders\n", i + 1,
                  sums.terms, found ? "one" : "none", sums.every_order.size());
      EXPECT_TRUE(found) << "particle " << i + 1 << ": LAMMPS' force should be the same terms summed in another order";
    }
  }
  EXPECT_GT(first, 0);
  std::printf("%s, mu %g: largest |dx| over %lld steps %.3g d\n", law, mu,
              static_cast<long long>(horizon), drift);
  EXPECT_LT(drift, 1e-8 * d);
}

TEST(LammpsPolydisperseSettle, SettleFrictionless) {
  if (!testing::have_lammps()) GTEST_SKIP() << "no lmp";
  compare_settle("gaussian", 0, 15000);
}

TEST(LammpsPolydisperseSettle, SettleFrictional) {
  if (!testing::have_lammps()) GTEST_SKIP() << "no lmp";
  compare_settle("uniform", 0.5, 9000);
}

}  // namespace
}  // namespace cvd::dem
