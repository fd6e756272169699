// The linear route beyond weak contacts, against damped dynamics on small
// boxes: gaps that the load closes (near contacts), and sliding contacts
// whose active set settles only with the consistent tangent of the cap;
// and the near-contact search against an all-pairs search.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>

#include "app/scene.hpp"
#include "dem/engine.hpp"
#include "dem/packing.hpp"
#include "dem/protocol.hpp"
#include "dem/static/linear_response.hpp"
#include "dem/static/near_contacts.hpp"

using cvd::Vec3;

using namespace cvd::dem;

namespace {

DemConfig scene(const std::string& toml) { return cvd::app::parse_scene_string(toml, "<test>").dem; }

// The 3 x 3 x 4 box (72 particles) at 1 mg, tight tolerances.
std::string small_box(double mu) {
  return "[box]\nn = 3\nlayers = 4\n[contact]\nmu = " + std::to_string(mu) +
         "\n[load]\nforce = 1.0\n[dem]\nsettle_ke_tol = 1e-22\nrelax_ke_tol = 1e-24\nforce_tol = 1e-10\n"
         "check_every = 500\nmax_steps = 5000000\n";
}

// The base's force on each particle [mg] (z), new contacts included.
std::vector<double> base_fz(const Snapshot& s) {
  std::vector<double> f(s.size(), 0.0);
  for (const auto& c : s.wall_contacts)
    if (c.wall == static_cast<int>(Wall::base)) f[c.i] += c.force[2];
  return f;
}

// Relative L2 distance of the base-force responses (final - initial).
double base_response_error(const Snapshot& initial, const Snapshot& final_a, const Snapshot& final_b) {
  const auto f0 = base_fz(initial), fa = base_fz(final_a), fb = base_fz(final_b);
  double num = 0, den = 0;
  for (std::size_t p = 0; p < f0.size(); ++p) {
    num += std::pow((fa[p] - f0[p]) - (fb[p] - f0[p]), 2);
    den += std::pow(fb[p] - f0[p], 2);
  }
  return std::sqrt(num / den);
}

std::vector<Vec3> load_of(const DemConfig& c, const Snapshot& s, const std::vector<long>& loaded) {
  std::vector<Vec3> load(s.size(), Vec3{0, 0, 0});
  for (long p : loaded) load[p][2] = -c.load.force / static_cast<double>(loaded.size());
  return load;
}

// Damped dynamics with the load applied in `increments` equal steps, each
// relaxed (the quasi-static path), from the settled state of a fresh engine.
ProtocolResult ramped_dynamics(const DemConfig& c, int increments) {
  Engine e(c, fcc_packing(c), 1);
  ProtocolResult out;
  e.setup();
  out.settle = damp_to_rest(e, c, Stage::settle, c.protocol.settle_ke_tol, kinetic_energy_bound(c, e.particles()), {},
                            {}, 0);
  e.setup();
  out.initial = e.snapshot();
  const auto loaded = loaded_particles(c.box, c.load.particles);
  for (int k = 1; k <= increments; ++k) {
    DemConfig level = c;
    level.load.force = c.load.force * k / increments;
    apply_load(e.particles(), level, loaded);
    e.setup();
    out.relax = damp_to_rest(e, c, Stage::relax, c.protocol.relax_ke_tol, kinetic_energy_bound(c, e.particles()), {},
                             out.settle, e.step_count());
  }
  e.setup();
  out.final_state = e.snapshot();
  return out;
}

}  // namespace

TEST(LinearPath, GapsThatTheLoadClosesBecomeContacts) {
  // Frictionless, 1 mg: in the settled box some neighbours sit a few 1e-6 d
  // apart, and the load pushes them together. Measured (base forces, and
  // the cg base map s_zz in brackets): with near contacts 10 closed, error
  // 3.9e-6 [3.9e-6]; without them 1.0e-1 [1.0e-1].
  const DemConfig c = scene(small_box(0.0));
  Engine e(c, fcc_packing(c), 1);
  const auto loaded = loaded_particles(c.box, c.load.particles);
  const ProtocolResult dyn = run_protocol(e, c, loaded, {});
  const auto load = load_of(c, dyn.initial, loaded);

  const LinearResponse with = linear_response(dyn.initial, c, load);
  LinearOptions without_near;
  without_near.near_contacts = false;
  const LinearResponse without = linear_response(dyn.initial, c, load, without_near);
  ASSERT_TRUE(with.active_set_converged);
  const double err_with = base_response_error(dyn.initial, apply_response(dyn.initial, with), dyn.final_state);
  const double err_without = base_response_error(dyn.initial, apply_response(dyn.initial, without), dyn.final_state);
  std::printf("near contacts: %ld watched, %ld closed, %d solves: base force error %.3e; without: %.3e\n",
              with.candidates, with.closed, with.active_set_rounds, err_with, err_without);
  EXPECT_GT(with.closed, 0);
  EXPECT_EQ(without.closed, 0);
  EXPECT_LT(err_with, 1e-4);
  EXPECT_GT(err_without, 1e-2);
  // The closed contacts appear in the final state, and every contact's
  // force is non-negative along its normal (no tension left).
  const Snapshot final_state = apply_response(dyn.initial, with);
  EXPECT_EQ(final_state.contacts.size() + final_state.wall_contacts.size(),
            dyn.initial.contacts.size() + dyn.initial.wall_contacts.size() + static_cast<std::size_t>(with.closed));
  for (const auto& pc : final_state.contacts)
    EXPECT_GE(pc.force[0] * pc.branch[0] + pc.force[1] * pc.branch[1] + pc.force[2] * pc.branch[2], -1e-12);
}

TEST(LinearPath, SlidingContactsSettleWithTheConsistentTangent) {
  // mu = 1, 1 mg on the 3 x 3 x 4 box: four contacts slide. The lagged-cap
  // rule (no tangential stiffness, the cap lagged one solve) does not settle
  // (63 solves with halved increments); the consistent tangent settles in 5.
  // The answer is the quasi-static one: dynamics with the load ramped in
  // finer increments comes closer to it (measured on the cg base map: 10
  // increments 8.0e-3, 40 increments 2.0e-3; the sudden load 5.3e-2).
  const DemConfig c = scene(small_box(1.0));
  const ProtocolResult ramp10 = ramped_dynamics(c, 10), ramp40 = ramped_dynamics(c, 40);
  const auto loaded = loaded_particles(c.box, c.load.particles);
  const auto load = load_of(c, ramp40.initial, loaded);

  const LinearResponse lin = linear_response(ramp40.initial, c, load);
  LinearOptions lagged;
  lagged.sliding_tangent = false;
  const LinearResponse old_rule = linear_response(ramp40.initial, c, load, lagged);
  const Snapshot lin_final = apply_response(ramp40.initial, lin);
  const double err10 = base_response_error(ramp40.initial, lin_final, ramp10.final_state);
  const double err40 = base_response_error(ramp40.initial, lin_final, ramp40.final_state);
  std::printf("consistent tangent: %d solves, %ld slid, converged %d; lagged caps: %d solves, converged %d; "
              "base force error vs 10-step ramp %.3e, vs 40-step ramp %.3e\n",
              lin.active_set_rounds, lin.slid, lin.active_set_converged, old_rule.active_set_rounds,
              old_rule.active_set_converged, err10, err40);
  EXPECT_TRUE(lin.active_set_converged);
  EXPECT_GT(lin.slid, 0);
  EXPECT_FALSE(old_rule.active_set_converged);
  EXPECT_LT(err40, 0.5 * err10);
  EXPECT_LT(err40, 5e-3);
}

TEST(NearContacts, CellListFindsWhatAllPairsFind) {
  // The FCC box with every centre moved by up to 0.02 d (deterministic
  // pseudo-random), one touching pair and one touching wall pair listed as
  // contacts: the cell list returns exactly the pairs and wall pairs an
  // all-pairs search finds with 0 < gap <= 0.03 d, the listed ones left out.
  const DemConfig c = scene("[box]\nn = 3\nlayers = 4\n");
  const Particles p = fcc_packing(c);
  Snapshot s;
  unsigned state = 12345;
  const auto jitter = [&] {
    state = state * 1103515245u + 12345u;
    return 0.02 * (static_cast<double>((state >> 8) & 0xffff) / 65535.0 - 0.5) * 2;
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    s.position.push_back({p.x[i] + jitter(), p.y[i] + jitter(), p.z[i] + jitter()});
    s.radius.push_back(p.radius[i]);
  }
  const double max_gap = 0.03;
  const auto planes = box_walls(c);
  std::set<std::pair<long, long>> pairs;
  std::set<std::pair<long, int>> walls;
  for (long i = 0; i < static_cast<long>(s.size()); ++i) {
    for (long j = i + 1; j < static_cast<long>(s.size()); ++j) {
      double d2 = 0;
      for (int a = 0; a < 3; ++a) d2 += std::pow(s.position[i][a] - s.position[j][a], 2);
      const double gap = std::sqrt(d2) - s.radius[i] - s.radius[j];
      if (gap > 0 && gap <= max_gap) pairs.insert({i, j});
      if (gap <= 0 && s.contacts.empty()) s.contacts.push_back(PairContact{static_cast<std::int32_t>(i), static_cast<std::int32_t>(j)});
    }
    for (int w = 0; w < wall_count; ++w) {
      const double gap = planes[w].sign * (s.position[i][planes[w].axis] - planes[w].position) - s.radius[i];
      if (gap > 0 && gap <= max_gap) walls.insert({i, w});
      if (gap <= 0 && s.wall_contacts.empty()) {
        WallContact wc;
        wc.i = static_cast<std::int32_t>(i);
        wc.wall = w;
        s.wall_contacts.push_back(wc);
      }
    }
  }
  // List one gap pair as a contact too: it must be left out.
  ASSERT_FALSE(pairs.empty());
  const auto listed = *pairs.begin();
  s.contacts.push_back(PairContact{static_cast<std::int32_t>(listed.second), static_cast<std::int32_t>(listed.first)});
  pairs.erase(pairs.begin());

  const NearContacts near = near_contacts(s, c, max_gap);
  std::set<std::pair<long, long>> found;
  for (const auto& q : near.pairs) {
    found.insert({q.i, q.j});
    double d2 = 0;
    for (int a = 0; a < 3; ++a) d2 += std::pow(s.position[q.i][a] - s.position[q.j][a], 2);
    EXPECT_NEAR(q.gap, std::sqrt(d2) - s.radius[q.i] - s.radius[q.j], 1e-14);
  }
  std::set<std::pair<long, int>> found_walls;
  for (const auto& q : near.walls) {
    found_walls.insert({q.i, q.wall});
    // The branch runs from the plane to the centre, as in WallContact.
    const double norm_branch = std::sqrt(q.branch[0] * q.branch[0] + q.branch[1] * q.branch[1] + q.branch[2] * q.branch[2]);
    EXPECT_NEAR(norm_branch - s.radius[q.i], q.gap, 1e-14);
  }
  std::printf("%zu gap pairs, %zu gap wall pairs within %.2g d\n", pairs.size(), walls.size(), max_gap);
  EXPECT_GT(pairs.size(), 10u);
  EXPECT_GT(walls.size(), 5u);
  EXPECT_EQ(found, pairs);
  EXPECT_EQ(found_walls, walls);
}
