// Derived numbers of docs/model.md §1-§2, checked against the values the
// specification states and against an independent stability computation.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "dem/derived.hpp"

using namespace cvd::dem;

TEST(DerivedNumbers, DefaultCollisionTimeAndRestitution) {
  DemConfig c;
  c.protocol.dt = 1e-4;
  const auto n = derive(c);
  EXPECT_NEAR(n.t_c_pair, 0.00704, 5e-6);  // docs/model.md §1
  EXPECT_NEAR(n.e_pair, 0.839, 5e-4);
  // Wall: m_eff = m.
  EXPECT_NEAR(n.t_c_wall, M_PI / std::sqrt(1e5 - 625.0), 1e-15);
}

TEST(DerivedNumbers, RestitutionOf088AtTwiceTheStiffness) {
  const double tc = collision_time(2e5, 50, 0.5);
  EXPECT_NEAR(restitution(50, tc), 0.88, 5e-3);  // docs/model.md §1
}

TEST(DerivedNumbers, BoxSidesAndParticleCounts) {
  ParticleParameters p;
  const int n[] = {7, 14, 28, 70};
  const double side[] = {10.19, 20.09, 39.89, 99.29};
  const long count[] = {1372, 5488, 21952, 137200};
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(box_side(n[i], p), side[i], 5e-3);
    EXPECT_EQ(particle_count(BoxParameters{n[i], n[i], 14}), count[i]);
  }
  BoxParameters b{7, 7, 14};
  EXPECT_NEAR(top_centre_height(b, p), 9.69, 5e-3);
  EXPECT_NEAR(top_centre_height(b, p) + 0.5, 10.19, 5e-3);
}

// Spectral radius of one velocity-Verlet step of x'' = -w^2 x - c x', with
// the damping seen at the half-step velocity (as LAMMPS does).
static double amplification(double w, double c, double dt) {
  const double tr = 2 - w * w * dt * dt - c * dt, det = 1 - c * dt;
  const std::complex<double> disc = std::sqrt(std::complex<double>(tr * tr - 4 * det));
  return std::max(std::abs((tr + disc) / 2.0), std::abs((tr - disc) / 2.0));
}

TEST(DerivedNumbers, StabilityBoundSeparatesStableFromUnstableSteps) {
  ContactParameters law;  // defaults: the tangential pair mode is the tightest
  const double bound = contact_stability_bound(law, 1.0, 0.5, false);
  const double m_t = 1.0 / 7.0, w = std::sqrt(law.kt / m_t), c = law.gamma_t * 0.5 / m_t;
  EXPECT_LT(amplification(w, c, 0.999 * bound), 1.0);
  EXPECT_GT(amplification(w, c, 1.001 * bound), 1.0);
  // The normal pair mode is looser.
  const double wn = std::sqrt(law.kn / 0.5);
  EXPECT_LT(amplification(wn, law.gamma_n, bound), 1.0);
  // Without tangential stiffness the normal mode sets the bound.
  law.kt = 0;
  const double normal_bound = contact_stability_bound(law, 1.0, 0.5, false);
  EXPECT_LT(amplification(wn, law.gamma_n, 0.999 * normal_bound), 1.0);
  EXPECT_GT(amplification(wn, law.gamma_n, 1.001 * normal_bound), 1.0);
}
