// The contact kernels against closed forms (docs/model.md §3).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "dem/contact_law.hpp"

namespace cvd::dem::law {
namespace {

const Params p{1e5, 1e5, 50, 25, 0.5, 1e-4};

TEST(ContactLaw, StaticOverlapGivesSpringForceAlongTheNormal) {
  // Centres 0.99 apart along a skew direction: F = k_n delta n.
  const double r = 0.99, nx = 0.6, ny = 0.0, nz = 0.8;
  const Geometry g = make_geometry(r * nx, r * ny, r * nz);
  double s[3] = {0, 0, 0};
  const Result res = evaluate(p, g, 1.0, 0.5, 0, 0, 0, 0, 0, 0, s, true);
  const double f = p.kn * (1.0 - r);
  EXPECT_NEAR(res.fx, f * nx, 1e-9);
  EXPECT_NEAR(res.fy, 0.0, 1e-12);
  EXPECT_NEAR(res.fz, f * nz, 1e-9);
  EXPECT_FALSE(res.sliding);
}

TEST(ContactLaw, NormalDampingOpposesTheApproach) {
  // i moves towards j at speed v along n: F_n = k_n delta + m_eff gamma_n v.
  const double r = 0.995, v = 0.3, meff = 0.5;
  const Geometry g = make_geometry(0, 0, r);
  double s[3] = {0, 0, 0};
  const Result res = evaluate(p, g, 1.0, meff, 0, 0, -v, 0, 0, 0, s, true);
  EXPECT_NEAR(res.fz, p.kn * (1 - r) + meff * p.gamma_n * v, 1e-9);
}

TEST(ContactLaw, TangentialSpringAndDashpotFromAFreshContact) {
  // Sliding velocity u along x, n along z: s = u dt after one step and
  // F_t = -(k_t u dt + m_eff gamma_t u) while below the Coulomb limit.
  const double r = 0.99, u = 0.01, meff = 0.5;
  const Geometry g = make_geometry(0, 0, r);
  double s[3] = {0, 0, 0};
  const Result res = evaluate(p, g, 1.0, meff, u, 0, 0, 0, 0, 0, s, true);
  EXPECT_NEAR(s[0], u * p.dt, 1e-18);
  EXPECT_NEAR(res.fx, -(p.kt * u * p.dt + meff * p.gamma_t * u), 1e-12);
  EXPECT_FALSE(res.sliding);
  // Torque on i: -R_i n x F_t = -0.5 (0,0,1) x (fx,0,0) = (0, -0.5 fx, 0).
  EXPECT_NEAR(-0.5 * res.tor2, -0.5 * res.fx, 1e-12);
  EXPECT_NEAR(res.tor1, 0.0, 1e-15);
}

TEST(ContactLaw, SpinAddsToTheContactVelocity) {
  // Equal spins w about y on both spheres: v_t at the contact = -(R_i w + R_j w) x n.
  const double r = 0.99, w = 0.2;
  const Geometry g = make_geometry(0, 0, r);
  const Vec wr = rotation_rate(0.5, 0, w, 0, 0.5, 0, w, 0, g);
  const Vec vt = tangential_velocity(g, 0, 0, 0, 0, wr.x, wr.y, wr.z);
  // (R_i + R_j) w y x n_z = w x; v_t = -w x (times r/r).
  EXPECT_NEAR(vt.x, -w * 1.0, 1e-15);
  EXPECT_NEAR(vt.y, 0.0, 1e-15);
}

TEST(ContactLaw, HistoryIsProjectedOntoTheTangentPlane) {
  const Geometry g = make_geometry(0, 0, 0.99);
  double s[3] = {1e-4, 0, 3e-5};
  advance_history(s, {0, 0, 0}, p.dt, g, true);
  EXPECT_NEAR(s[2], 0.0, 1e-20);
  EXPECT_DOUBLE_EQ(s[0], 1e-4);
  // During setup (no update) the history is left alone.
  double t[3] = {1e-4, 0, 3e-5};
  advance_history(t, {1, 1, 1}, p.dt, g, false);
  EXPECT_DOUBLE_EQ(t[2], 3e-5);
}

TEST(ContactLaw, CoulombCapLimitsTheForceAndResetsTheHistory) {
  const double r = 0.999, meff = 0.5, u = 2.0;
  const Geometry g = make_geometry(0, 0, r);
  double s[3] = {5e-3, 0, 0};
  const Result res = evaluate(p, g, 1.0, meff, u, 0, 0, 0, 0, 0, s, true);
  ASSERT_TRUE(res.sliding);
  const double fn = p.kn * (1 - r);  // no normal motion: undamped normal force
  EXPECT_NEAR(std::hypot(res.fx, res.fy), p.mu * fn, 1e-9);
  // The rescaled history with the dashpot reproduces the capped force.
  const double spring_and_dashpot = -(p.kt * s[0] + meff * p.gamma_t * u);
  EXPECT_NEAR(spring_and_dashpot, res.fx, 1e-9);
}

TEST(ContactLaw, CapUsesTheDampedNormalForce) {
  // Separating contact: damping lowers |F_n|, and the cap follows it.
  const double r = 0.999, meff = 0.5, vsep = 0.5;
  const Geometry g = make_geometry(0, 0, r);
  double s[3] = {1e-2, 0, 0};
  const Result res = evaluate(p, g, 1.0, meff, 0, 0, vsep, 0, 0, 0, s, true);
  const double fn = std::fabs(p.kn * (1 - r) - meff * p.gamma_n * vsep);
  EXPECT_NEAR(std::fabs(res.fx), p.mu * fn, 1e-9);
}

TEST(ContactLaw, WallIsThePairLawWithZeroRadiusAndItsOwnMass) {
  // A sphere of radius 0.5 at height 0.49 above a wall and the same law with
  // radsum = R and m_eff = m: F = k_n (R - h).
  const Geometry g = make_geometry(0, 0, 0.49);
  double s[3] = {0, 0, 0};
  const Vec wr = rotation_rate_wall(0.5, 0, 0, 0, g);
  const Result res = evaluate(p, g, 0.5, 1.0, 0, 0, -0.1, wr.x, wr.y, wr.z, s, true);
  EXPECT_NEAR(res.fz, p.kn * 0.01 + 1.0 * p.gamma_n * 0.1, 1e-9);
  EXPECT_DOUBLE_EQ(effective_mass(1, 1), 0.5);
}

// The evaluator's two lane types on the same states: the Scalar form's
// early exits (no contact, below the Coulomb limit) must not change a bit
// of what the branch-free Lane form (the vector kernels') computes. States
// drawn to cover open pairs, sticking and sliding contacts, zero histories,
// setup calls and walls.
template <bool Update>
void expect_lane_types_agree(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Params q{1e5, 2e4, 50, 25, 0.4, 1e-4};
  auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  int sliding = 0, sticking = 0, open = 0;
  for (int k = 0; k < 20000; ++k) {
    const double r = 0.985 + 0.02 * (0.5 + 0.5 * u(rng));  // about a third open
    const double nx = u(rng), ny = u(rng), nz = u(rng);
    const double nn = std::sqrt(nx * nx + ny * ny + nz * nz);
    const double dx = r * nx / nn, dy = r * ny / nn, dz = r * nz / nn;
    const double hist = k % 7 == 0 ? 0.0 : 1e-3;
    const Vec s0{hist * u(rng), hist * u(rng), hist * u(rng)};
    const Vec vr{u(rng), u(rng), u(rng)}, wi{u(rng), u(rng), u(rng)}, wj{u(rng), u(rng), u(rng)};
    Vec sa = s0, sb = s0;
    const Result a = pair_contact<Scalar, Update>(q, dx, dy, dz, 0.5, 0.5, 0.5, vr, wi, wj, sa);
    const Result b = pair_contact<Lane, Update>(q, dx, dy, dz, 0.5, 0.5, 0.5, vr, wi, wj, sb);
    ASSERT_EQ(a.touching, b.touching) << k;
    ASSERT_EQ(a.sliding, b.sliding) << k;
    for (auto [x, y] : {std::pair{a.fx, b.fx}, {a.fy, b.fy}, {a.fz, b.fz}, {a.tor1, b.tor1},
                        {a.tor2, b.tor2}, {a.tor3, b.tor3}, {sa.x, sb.x}, {sa.y, sb.y},
                        {sa.z, sb.z}})
      ASSERT_TRUE(same(x, y)) << "state " << k << ": " << x << " vs " << y;
    Vec wa = s0, wb = s0;
    const Result c = wall_contact<Scalar, Update>(q, 0, 0, dz, 0.5, 1.0, vr, wi, wa);
    const Result d = wall_contact<Lane, Update>(q, 0, 0, dz, 0.5, 1.0, vr, wi, wb);
    ASSERT_EQ(c.touching, d.touching) << k;
    for (auto [x, y] : {std::pair{c.fx, d.fx}, {c.fz, d.fz}, {c.tor2, d.tor2}, {wa.x, wb.x},
                        {wa.z, wb.z}})
      ASSERT_TRUE(same(x, y)) << "wall state " << k;
    open += !a.touching;
    sliding += a.sliding;
    sticking += a.touching && !a.sliding;
  }
  // The draw reached every branch.
  EXPECT_GT(open, 1000);
  EXPECT_GT(sliding, 200);
  EXPECT_GT(sticking, 1000);
}

TEST(ContactLaw, ScalarAndLaneFormsGiveTheSameBits) {
  std::mt19937_64 rng(12345);
  expect_lane_types_agree<true>(rng);
  expect_lane_types_agree<false>(rng);
}

}  // namespace
}  // namespace cvd::dem::law
