// The static minimiser against the DEM's own forces and against damped
// dynamics on small boxes: its end state is in equilibrium by compute_forces,
// damped dynamics holds it at rest, contacts that a pull opens are dropped,
// every contact respects the Coulomb limit, and the settled state agrees
// with the damped-dynamics settle (closely without friction, where the
// static state does not depend on the path; the frictional difference is
// measured and bounded).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "app/scene.hpp"
#include "dem/engine.hpp"
#include "dem/packing.hpp"
#include "dem/protocol.hpp"
#include "dem/static/fire.hpp"
#include "dem/static/minimiser.hpp"

using cvd::Vec3;

using namespace cvd::dem;

namespace {

DemConfig scene(const std::string& toml) { return cvd::app::parse_scene_string(toml, "<test>").dem; }

std::string small_box(double mu, int n = 3, int layers = 4) {
  return "[box]\nn = " + std::to_string(n) + "\nlayers = " + std::to_string(layers) +
         "\n[contact]\nmu = " + std::to_string(mu) +
         "\n[load]\nforce = 0\n[dem]\nsettle_ke_tol = 1e-22\nrelax_ke_tol = 1e-22\n"
         "force_tol = 1e-10\ncheck_every = 500\nmax_steps = 3000000\n";
}

double norm(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

// Largest |f_t| / (mu f_n) over every contact of a snapshot.
double coulomb_ratio(const Snapshot& s, double mu) {
  double worst = 0;
  auto check = [&](const Vec3& f, const Vec3& branch) {
    const double r = norm(branch);
    const Vec3 n{branch[0] / r, branch[1] / r, branch[2] / r};
    const double fn = f[0] * n[0] + f[1] * n[1] + f[2] * n[2];
    const Vec3 ft{f[0] - fn * n[0], f[1] - fn * n[1], f[2] - fn * n[2]};
    worst = std::max(worst, norm(ft) / (mu * fn));
  };
  for (const auto& c : s.contacts) check(c.force, c.branch);
  for (const auto& c : s.wall_contacts) check(c.force, c.branch);
  return worst;
}

// Damped dynamics from the minimiser's state: the largest displacement [d]
// over `steps` steps and the kinetic energy per particle at the end [mgd].
std::pair<double, double> hold(Engine& e, int steps) {
  const auto x0 = e.particles().x, y0 = e.particles().y, z0 = e.particles().z;
  e.setup();
  e.run(steps);
  double drift = 0;
  const auto& p = e.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    drift = std::max(drift, std::sqrt(std::pow(p.x[i] - x0[i], 2) + std::pow(p.y[i] - y0[i], 2) +
                                      std::pow(p.z[i] - z0[i], 2)));
  return {drift, e.kinetic_energy().total() / static_cast<double>(p.size())};
}

bool settle_by_fire(Engine& e, const DemConfig& c) {
  FireOptions o;
  o.force_tol = c.protocol.force_tol;
  const double factor = 5.0;  // as the route (static_route.cpp)
  const FireResult r = fire_relax_scaled(e, c, factor, o);
  std::printf("FIRE (dt x %g): %s in %lld steps (%lld restarts), largest force %.2e mg, torque %.2e; %.3f s\n",
              factor, r.converged ? "converged" : r.reason.c_str(), static_cast<long long>(r.steps),
              static_cast<long long>(r.restarts), r.max_force, r.max_torque, r.seconds);
  return r.converged;
}

MinimiserResult settle_by_minimiser(Engine& e, const DemConfig& c) {
  MinimiserOptions o;
  o.force_tol = c.protocol.force_tol;
  const MinimiserResult r = minimise(e, o);
  std::printf("minimiser: %s in %d iterations (%d factorisations, %d halvings), %ld unknowns, "
              "largest force %.2e -> %.2e mg, torque %.2e; %ld pair + %ld wall contacts, %ld sliding, "
              "%ld opened, %ld closed; %.3f s\n",
              r.converged ? "converged" : r.reason.c_str(), r.iterations, r.factorisations, r.halvings,
              r.unknowns, r.initial_max_force, r.max_force, r.max_torque, r.pair_contacts,
              r.wall_contacts, r.sliding, r.opened, r.closed, r.seconds);
  return r;
}

struct Difference {
  double position;    // largest |x_min - x_dyn| [d]
  double base_force;  // relative L2 of the base contact forces
  double contacts;    // relative L2 of the pair contact forces (matched by i, j)
};

enum class Solver { newton, fire, ring_down_fire };

Difference against_dynamics(double mu, Solver solver) {
  const DemConfig c = scene(small_box(mu));
  // The damped-dynamics settle, once per friction (the frictionless one is slow).
  static std::map<double, ProtocolResult> references;
  if (!references.count(mu)) {
    Engine dyn(c, fcc_packing(c), 1);
    references[mu] = run_protocol(dyn, c, {}, {});
  }
  const ProtocolResult& ref = references[mu];
  Engine e(c, fcc_packing(c), 1);
  if (solver == Solver::newton) {
    const MinimiserResult r = settle_by_minimiser(e, c);
    EXPECT_TRUE(r.converged) << r.reason;
  } else {
    if (solver == Solver::ring_down_fire) {  // as the route's frictional settle (static_route.cpp)
      e.setup();
      e.run(5000);  // 100 t_c of damped dynamics: the fall and its rebound
    }
    EXPECT_TRUE(settle_by_fire(e, c));
  }
  e.setup();
  const Snapshot s = e.snapshot();
  const Snapshot& d = ref.initial;
  Difference out{0, 0, 0};
  for (std::size_t i = 0; i < s.size(); ++i)
    for (int a = 0; a < 3; ++a)
      out.position = std::max(out.position, std::fabs(s.position[i][a] - d.position[i][a]));
  double num = 0, den = 0;
  std::vector<double> base(s.size(), 0.0);
  for (const auto& w : s.wall_contacts)
    if (w.wall == 0) base[w.i] = w.force[2];
  for (const auto& w : d.wall_contacts)
    if (w.wall == 0) num += std::pow(base[w.i] - w.force[2], 2), den += w.force[2] * w.force[2];
  out.base_force = std::sqrt(num / den);
  num = den = 0;
  for (const auto& cd : d.contacts) {
    Vec3 f{0, 0, 0};
    for (const auto& cs : s.contacts)
      if (cs.i == cd.i && cs.j == cd.j) f = cs.force;
    for (int a = 0; a < 3; ++a) num += std::pow(f[a] - cd.force[a], 2), den += cd.force[a] * cd.force[a];
  }
  out.contacts = std::sqrt(num / den);
  std::printf("%s settle vs damped dynamics (mu = %g): positions %.3e d, base forces %.3e, "
              "contact forces %.3e (rel. L2); dynamics %lld steps\n",
              solver == Solver::newton ? "Newton" : solver == Solver::fire ? "FIRE" : "ring-down + FIRE",
              mu, out.position, out.base_force, out.contacts, static_cast<long long>(ref.settle.steps));
  return out;
}

}  // namespace

TEST(StaticMinimiser, SettledStateIsInEquilibriumAndHeldByDynamics) {
  for (double mu : {0.0, 1.0}) {
    const DemConfig c = scene(small_box(mu, 4, 6));
    Engine e(c, fcc_packing(c), 1);
    ASSERT_TRUE(settle_by_fire(e, c));
    // The DEM's own force call, independently of the solver's bookkeeping.
    const auto [f, t] = static_residual(e);
    EXPECT_LT(f, c.protocol.force_tol);
    EXPECT_LT(t, c.protocol.force_tol);
    e.setup();
    const Snapshot s = e.snapshot();
    // The weight of the packing is carried by the walls.
    double wall_fz = 0;
    for (const auto& w : s.wall_contacts) wall_fz += w.force[2];
    EXPECT_NEAR(wall_fz, static_cast<double>(s.size()), 1e-8 * s.size());
    if (mu > 0) {
      EXPECT_LE(coulomb_ratio(s, mu), 1 + 1e-9);
    }
    const auto [drift, ke] = hold(e, 2000);
    std::printf("mu = %g: held by damped dynamics for 2000 steps: drift %.2e d, KE/particle %.2e mgd\n",
                mu, drift, ke);
    EXPECT_LT(drift, 1e-9);
    EXPECT_LT(ke, c.protocol.settle_ke_tol);
  }
}

TEST(StaticMinimiser, FrictionlessSettleEqualsDampedDynamics) {
  // No friction: the static state does not depend on the path.
  for (Solver solver : {Solver::newton, Solver::fire}) {
    const Difference d = against_dynamics(0.0, solver);
    EXPECT_LT(d.position, 1e-9);
    EXPECT_LT(d.base_force, 1e-6);
    EXPECT_LT(d.contacts, 1e-6);
  }
}

TEST(StaticMinimiser, FrictionalSettleNearDampedDynamics) {
  // Friction makes the static state depend on the path (dynamics falls and
  // rings at t_c/50, FIRE at 5x that step with its velocity mixing): the
  // states differ; the difference is printed and bounded. The route's
  // frictional settle runs 100 t_c of damped dynamics (the fall and its
  // rebound) before FIRE and comes closer.
  const Difference d = against_dynamics(1.0, Solver::fire);
  EXPECT_LT(d.position, 1e-4);
  EXPECT_LT(d.base_force, 0.5);
  const Difference o = against_dynamics(1.0, Solver::ring_down_fire);
  // Once the fall and rebound have set which contacts slipped, the static
  // finish lands on the dynamics' own state (measured 4e-14 d, 4e-11).
  EXPECT_LT(o.position, 1e-9);
  EXPECT_LT(o.base_force, 1e-6);
  EXPECT_LT(o.contacts, 1e-6);
}

TEST(StaticMinimiser, ActiveSetDropsAContactThatAPullOpens) {
  // A bottom-layer particle pulled up by 3 mg more than its base contact
  // carries pushes into the particles above and pulls away from some of its
  // neighbours: Newton's active set must drop the contacts that open (a
  // contact in tension would be a wrong answer) and find the equilibrium.
  for (double mu : {0.0, 1.0}) {
    const DemConfig c = scene(small_box(mu, 3, 4));
    Engine e(c, fcc_packing(c), 1);
    ASSERT_TRUE(settle_by_fire(e, c));
    e.setup();
    const Snapshot settled = e.snapshot();
    // The bottom particle nearest the centre and its base contact force.
    long pulled = -1;
    double base = 0, best = 1e9;
    for (const auto& w : settled.wall_contacts) {
      if (w.wall != 0) continue;
      const auto& x = settled.position[w.i];
      if (x[0] * x[0] + x[1] * x[1] < best) best = x[0] * x[0] + x[1] * x[1], pulled = w.i, base = w.force[2];
    }
    ASSERT_GE(pulled, 0);
    const double pull_excess = 3.0;
    e.particles().fext_z[pulled] = base + pull_excess;
    MinimiserOptions o;
    o.force_tol = c.protocol.force_tol;
    o.gravity_start = 1;
    const MinimiserResult r = minimise(e, o);
    std::printf("mu = %g: pull %.3f mg on particle %ld (base contact %.3f mg): %s in %d iterations, "
                "%ld opened, %ld closed\n", mu, base + pull_excess, pulled, base,
                r.converged ? "converged" : r.reason.c_str(), r.iterations, r.opened, r.closed);
    ASSERT_TRUE(r.converged) << r.reason;
    const auto [f, t] = static_residual(e);
    EXPECT_LT(f, c.protocol.force_tol);
    EXPECT_LT(t, c.protocol.force_tol);
    e.setup();
    const Snapshot s = e.snapshot();
    // Contacts of the settled state that the pull opened are gone from the
    // final one (each pair is listed once, i < j), and none left is in tension.
    long dropped = 0;
    for (const auto& c0 : settled.contacts) {
      bool kept = false;
      for (const auto& c1 : s.contacts) kept = kept || (c1.i == c0.i && c1.j == c0.j);
      dropped += !kept;
    }
    std::printf("  %ld settled pair contacts dropped\n", dropped);
    EXPECT_GT(dropped, 0);
    for (const auto& c1 : s.contacts)
      EXPECT_GT(c1.force[0] * c1.branch[0] + c1.force[1] * c1.branch[1] + c1.force[2] * c1.branch[2], 0);
    EXPECT_GT(s.position[pulled][2], settled.position[pulled][2]);
    if (mu > 0) {
      EXPECT_LE(coulomb_ratio(s, mu), 1 + 1e-9);
    }
    const auto [drift, ke] = hold(e, 2000);
    EXPECT_LT(drift, 1e-9);
  }
}

TEST(StaticMinimiser, FrictionalResponseRespectsCoulomb) {
  // A load of 2 mg on a settled frictional box: Newton with the active set
  // converges, every contact within the Coulomb limit, the load carried by
  // the walls, and the state held by damped dynamics.
  const DemConfig c = scene(small_box(1.0, 4, 6));
  Engine e(c, fcc_packing(c), 1);
  ASSERT_TRUE(settle_by_fire(e, c));
  const auto loaded = loaded_particles(c.box, 2);
  apply_load(e.particles(), c, loaded);
  for (long i : loaded) e.particles().fext_z[i] = -1.0;
  MinimiserOptions o;
  o.force_tol = c.protocol.force_tol;
  o.gravity_start = 1;
  const MinimiserResult r = minimise(e, o);
  std::printf("response to 2 mg: %s in %d iterations (%d factorisations), %ld sliding\n",
              r.converged ? "converged" : r.reason.c_str(), r.iterations, r.factorisations, r.sliding);
  ASSERT_TRUE(r.converged) << r.reason;
  e.setup();
  const Snapshot s = e.snapshot();
  EXPECT_LE(coulomb_ratio(s, 1.0), 1 + 1e-9);
  double wall_fz = 0;
  for (const auto& w : s.wall_contacts) wall_fz += w.force[2];
  EXPECT_NEAR(wall_fz, static_cast<double>(s.size()) + 2.0, 1e-8 * s.size());
  const auto [drift, ke] = hold(e, 2000);
  EXPECT_LT(drift, 1e-9);
}
