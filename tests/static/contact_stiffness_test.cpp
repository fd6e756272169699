// The linearised contact law against central finite differences of the DEM's
// own contact kernels (dem/contact_law.hpp, the LAMMPS gran/hooke/history
// law), with the body increments fed through the history as the integrator
// would (v dt = displacement), and damping off so only the springs remain.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dem/contact_law.hpp"
#include "dem/static/contact_stiffness.hpp"

using namespace cvd::dem;
using cvd::Vec3;

namespace {

struct Body {
  Vec3 x, v{0, 0, 0}, w{0, 0, 0};
  double radius = 0.5, mass = 1.0;
};

constexpr double dt = 1e-4;

law::Params springs(double mu) { return {1e5, 1e5, 0.0, 0.0, mu, dt}; }

// Force on i and torques on i and j from the DEM kernel.
stiffness::Increment kernel_pair(const Body& i, const Body& j, double* shear, double mu) {
  const law::Geometry g = law::make_geometry(i.x[0] - j.x[0], i.x[1] - j.x[1], i.x[2] - j.x[2]);
  const law::Vec wr = law::rotation_rate(i.radius, i.w[0], i.w[1], i.w[2], j.radius, j.w[0],
                                         j.w[1], j.w[2], g);
  const law::Result r = law::evaluate(springs(mu), g, i.radius + j.radius,
                                      law::effective_mass(i.mass, j.mass), i.v[0] - j.v[0],
                                      i.v[1] - j.v[1], i.v[2] - j.v[2], wr.x, wr.y, wr.z, shear, true);
  return {{r.fx, r.fy, r.fz}, {-i.radius * r.tor1, -i.radius * r.tor2, -i.radius * r.tor3},
          {-j.radius * r.tor1, -j.radius * r.tor2, -j.radius * r.tor3}};
}

// A particle on the base plane z = 0.
stiffness::Increment kernel_wall(const Body& i, double* shear, double mu) {
  const law::Geometry g = law::make_geometry(0, 0, i.x[2]);
  const law::Vec wr = law::rotation_rate_wall(i.radius, i.w[0], i.w[1], i.w[2], g);
  const law::Result r = law::evaluate(springs(mu), g, i.radius, i.mass, i.v[0], i.v[1], i.v[2],
                                      wr.x, wr.y, wr.z, shear, true);
  return {{r.fx, r.fy, r.fz}, {-i.radius * r.tor1, -i.radius * r.tor2, -i.radius * r.tor3}, {0, 0, 0}};
}

double max_abs(const Vec3& a) { return std::max({std::fabs(a[0]), std::fabs(a[1]), std::fabs(a[2])}); }

// Moves unknown k (0-2 u_i, 3-5 th_i, 6-8 u_j, 9-11 th_j) by h, as one step of the integrator.
void move(Body& i, Body& j, int k, double h) {
  Body& b = k < 6 ? i : j;
  const int a = k % 3;
  if (k % 6 < 3) {
    b.x[a] += h;
    b.v[a] = h / dt;
  } else {
    b.w[a] = h / dt;
  }
}

stiffness::ContactState standing(const stiffness::Increment& f0, const Vec3& branch, double ri,
                                 double rj, bool wall) {
  stiffness::ContactState c;
  const double r = std::sqrt(stiffness::dot(branch, branch));
  c.n = stiffness::scale(1 / r, branch);
  c.r = r;
  c.f_normal = stiffness::dot(f0.force_i, c.n);
  c.f_tangential = stiffness::project(c.n, f0.force_i);
  c.ri = ri;
  c.rj = rj;
  c.kn = 1e5;
  c.kt = 1e5;
  c.wall = wall;
  return c;
}

}  // namespace

TEST(ContactStiffness, StickingPairMatchesFiniteDifferencesOfTheKernel) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 5; ++trial) {
    Vec3 n{g(rng), g(rng), g(rng)};
    n = stiffness::scale(1 / std::sqrt(stiffness::dot(n, n)), n);
    Body i, j;
    i.radius = 0.5, j.radius = 0.5 + 0.05 * trial;
    j.x = {0.1, -0.2, 0.3};
    const double r = i.radius + j.radius - 0.004;
    i.x = stiffness::add(j.x, stiffness::scale(r, n));
    // A standing shear history well inside the Coulomb cone (mu = 1).
    const Vec3 s0 = stiffness::scale(1e-3, stiffness::project(n, Vec3{g(rng), g(rng), g(rng)}));
    double shear[3] = {s0[0], s0[1], s0[2]};
    Body i0 = i, j0 = j;
    double probe[3] = {s0[0], s0[1], s0[2]};
    const auto f0 = kernel_pair(i0, j0, probe, 1.0);  // a zero step: history unchanged
    const auto c = standing(f0, stiffness::sub(i.x, j.x), i.radius, j.radius, false);
    ASSERT_GT(c.f_normal, 0);
    ASSERT_GT(stiffness::dot(c.f_tangential, c.f_tangential), 1.0);  // a real standing F_t

    const double h = 1e-7;
    for (int k = 0; k < 12; ++k) {
      Body ip = i, jp = j, im = i, jm = j;
      move(ip, jp, k, h);
      move(im, jm, k, -h);
      double sp[3] = {shear[0], shear[1], shear[2]}, sm[3] = {shear[0], shear[1], shear[2]};
      const auto fp = kernel_pair(ip, jp, sp, 1.0), fm = kernel_pair(im, jm, sm, 1.0);
      Vec3 u[4] = {};
      u[k / 3][k % 3] = 1.0;
      const auto lin = stiffness::increment(c, u[0], u[1], u[2], u[3]);
      const double scale = 1e5;  // k_n: the size of the largest entries
      for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR((fp.force_i[a] - fm.force_i[a]) / (2 * h), lin.force_i[a], 1e-6 * scale)
            << "trial " << trial << " unknown " << k << " force " << a;
        EXPECT_NEAR((fp.torque_i[a] - fm.torque_i[a]) / (2 * h), lin.torque_i[a], 1e-6 * scale)
            << "trial " << trial << " unknown " << k << " torque_i " << a;
        EXPECT_NEAR((fp.torque_j[a] - fm.torque_j[a]) / (2 * h), lin.torque_j[a], 1e-6 * scale)
            << "trial " << trial << " unknown " << k << " torque_j " << a;
      }
    }
  }
}

TEST(ContactStiffness, GeometricTermsAreResolvedByTheCheck) {
  // The check above must be able to see the geometric terms: they are
  // f/r ~ 4e2, far above its tolerance of 0.1.
  stiffness::ContactState c{{0, 0, 1}, 0.996, 400.0, {100.0, 0, 0}, 0.5, 0.5, 1e5, 1e5, false};
  const auto lin = stiffness::increment(c, {1, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0});
  c.f_normal = 0;
  c.f_tangential = {0, 0, 0};
  const auto bare = stiffness::increment(c, {1, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0});
  EXPECT_GT(max_abs(stiffness::sub(lin.force_i, bare.force_i)), 100.0);
}

TEST(ContactStiffness, StickingWallContactMatchesFiniteDifferences) {
  Body i;
  i.x = {0.3, -0.1, 0.497};
  const Vec3 s0{4e-4, -2e-4, 0};
  double probe[3] = {s0[0], s0[1], s0[2]};
  const auto f0 = kernel_wall(i, probe, 1.0);
  const auto c = standing(f0, {0, 0, i.x[2]}, i.radius, 0.0, true);
  ASSERT_GT(c.f_normal, 0);
  Body dummy;
  const double h = 1e-7;
  for (int k = 0; k < 6; ++k) {
    Body ip = i, im = i, dp = dummy, dm = dummy;
    move(ip, dp, k, h);
    move(im, dm, k, -h);
    double sp[3] = {s0[0], s0[1], s0[2]}, sm[3] = {s0[0], s0[1], s0[2]};
    const auto fp = kernel_wall(ip, sp, 1.0), fm = kernel_wall(im, sm, 1.0);
    Vec3 u[4] = {};
    u[k / 3][k % 3] = 1.0;
    const auto lin = stiffness::increment(c, u[0], u[1], u[2], u[3]);
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR((fp.force_i[a] - fm.force_i[a]) / (2 * h), lin.force_i[a], 0.1) << k << " " << a;
      EXPECT_NEAR((fp.torque_i[a] - fm.torque_i[a]) / (2 * h), lin.torque_i[a], 0.1) << k << " " << a;
    }
  }
}

TEST(ContactStiffness, FrictionlessAndSlidingContactsKeepOnlyTheNormalPart) {
  // mu = 0 in the kernel: the finite differences have no tangential stiffness;
  // the linear law with kt = 0 agrees, geometric normal term included.
  Body i, j;
  j.x = {0, 0, 0};
  i.x = {0.3, 0.4, std::sqrt(0.995 * 0.995 - 0.25)};
  double none[3] = {0, 0, 0};
  const auto f0 = kernel_pair(i, j, none, 0.0);
  auto c = standing(f0, stiffness::sub(i.x, j.x), 0.5, 0.5, false);
  c.kt = 0;
  const double h = 1e-7;
  for (int k = 0; k < 12; ++k) {
    Body ip = i, jp = j, im = i, jm = j;
    move(ip, jp, k, h);
    move(im, jm, k, -h);
    double sp[3] = {0, 0, 0}, sm[3] = {0, 0, 0};
    const auto fp = kernel_pair(ip, jp, sp, 0.0), fm = kernel_pair(im, jm, sm, 0.0);
    Vec3 u[4] = {};
    u[k / 3][k % 3] = 1.0;
    const auto lin = stiffness::increment(c, u[0], u[1], u[2], u[3]);
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR((fp.force_i[a] - fm.force_i[a]) / (2 * h), lin.force_i[a], 0.1) << k << " " << a;
  }
}

TEST(ContactStiffness, RigidMotionsOfAnUnstressedContactCostNothing) {
  // Two spheres just touching: a rigid translation or rotation of the pair
  // changes neither force nor torques (the null space of a free cluster).
  stiffness::ContactState c{{0.6, 0.0, 0.8}, 1.0, 0.0, {0, 0, 0}, 0.5, 0.5, 1e5, 1e5, false};
  const Vec3 xi{0.3, 0.0, 0.4}, xj{-0.3, 0.0, -0.4};  // centres about the origin
  for (int a = 0; a < 3; ++a) {
    Vec3 e{0, 0, 0};
    e[a] = 1;
    const auto t = stiffness::increment(c, e, {0, 0, 0}, e, {0, 0, 0});
    EXPECT_LT(max_abs(t.force_i) + max_abs(t.torque_i) + max_abs(t.torque_j), 1e-9);
    const auto r = stiffness::increment(c, stiffness::cross(e, xi), e, stiffness::cross(e, xj), e);
    EXPECT_LT(max_abs(r.force_i) + max_abs(r.torque_i) + max_abs(r.torque_j), 1e-9) << a;
  }
  // With an overlap delta the LAMMPS law's rotation term uses the radii, not
  // the contact distances: a rigid rotation then shears the contact by
  // delta w x n, a documented O(delta/d) departure from objectivity.
  c.r = 0.99;
  const Vec3 yi{0.297, 0.0, 0.396}, yj{-0.297, 0.0, -0.396};
  const auto r = stiffness::increment(c, stiffness::cross({0, 1, 0}, yi), {0, 1, 0},
                                      stiffness::cross({0, 1, 0}, yj), {0, 1, 0});
  EXPECT_NEAR(max_abs(r.force_i), 1e5 * 0.01 * 0.8, 1e-6);  // |delta (e x n)|_max = 0.01 * 0.8
}
