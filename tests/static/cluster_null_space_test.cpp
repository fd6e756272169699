// The rigid-body modes of a free cluster (no walls, no gravity) against the
// null space of its assembled stiffness (network_stiffness.hpp).
//
// The cluster: 8 spheres of radii 0.4-0.6 d, each after the first three
// placed touching three earlier ones (a Henneberg construction: 3 new bars
// per new node keep a bar framework minimally rigid), 18 contacts. Counting
// constraints: a sticking contact fixes the 3 components of the relative
// motion of its contact point, so 18 contacts x 3 = 54 >= 6 x 8 - 6 and only
// the 6 rigid modes should be free; a frictionless contact fixes 1, and the
// 18 bars leave the 3 x 8 translations rigid (3 x 8 - 18 = 6) but all 24
// spins free: 6 + 24 zero modes.
//
// A free cluster of repulsive contacts cannot be in equilibrium with forces
// in it (the virial sum_c f_n r_c = sum_i x_i . F_i vanishes only when every
// f_n does), so the stressed variant checks the objectivity of the law
// instead: a rigid rotation should turn the standing loads with it.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <cstdio>
#include <random>

#include "dem/static/network_stiffness.hpp"

using namespace cvd::dem;
using cvd::Vec3;

namespace {

constexpr double kn = 1e5, kt = 0.5e5, mu = 0.5;

struct Cluster {
  std::vector<Vec3> x;
  std::vector<double> radius;
  std::vector<std::pair<long, long>> touching;
  long size() const { return static_cast<long>(x.size()); }
};

double norm(const Vec3& v) { return std::sqrt(stiffness::dot(v, v)); }

// The point at distances d[0..2] from c[0..2] on the side of the plane of c
// away from `away` (trilateration); false when the distances do not meet.
bool trilaterate(const Vec3 c[3], const double d[3], const Vec3& away, Vec3& out) {
  const Vec3 e21 = stiffness::sub(c[1], c[0]), e31 = stiffness::sub(c[2], c[0]);
  const double b = norm(e21);
  const Vec3 ex = stiffness::scale(1 / b, e21);
  const double i = stiffness::dot(ex, e31);
  const Vec3 ey0 = stiffness::sub(e31, stiffness::scale(i, ex));
  const double j = norm(ey0);
  const Vec3 ey = stiffness::scale(1 / j, ey0), ez = stiffness::cross(ex, ey);
  const double px = (d[0] * d[0] - d[1] * d[1] + b * b) / (2 * b);
  const double py = (d[0] * d[0] - d[2] * d[2] + i * i + j * j) / (2 * j) - i / j * px;
  const double pz2 = d[0] * d[0] - px * px - py * py;
  if (pz2 <= 0) return false;
  const double side = stiffness::dot(stiffness::sub(away, c[0]), ez) > 0 ? -1.0 : 1.0;
  out = stiffness::add(c[0], stiffness::add(stiffness::scale(px, ex),
                                            stiffness::add(stiffness::scale(py, ey),
                                                           stiffness::scale(side * std::sqrt(pz2), ez))));
  return true;
}

// Spheres whose listed pairs overlap by delta(k) (0: just touching) and
// whose other pairs are at least 0.05 d apart.
template <class Overlap>
Cluster build_cluster(int count, unsigned seed, Overlap delta) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> rad(0.4, 0.6);
  Cluster c;
  for (int k = 0; k < 3; ++k) c.radius.push_back(rad(rng));
  // A triangle in the plane z = 0.
  const double d01 = c.radius[0] + c.radius[1] - delta(0), d02 = c.radius[0] + c.radius[2] - delta(1),
               d12 = c.radius[1] + c.radius[2] - delta(2);
  const double px = (d01 * d01 + d02 * d02 - d12 * d12) / (2 * d01);
  c.x = {{0, 0, 0}, {d01, 0, 0}, {px, std::sqrt(d02 * d02 - px * px), 0}};
  c.touching = {{0, 1}, {0, 2}, {1, 2}};
  std::uniform_int_distribution<int> pick(0, 1 << 30);
  while (c.size() < count) {
    const long n = c.size();
    const double r = rad(rng);
    long t[3];
    for (long& v : t) v = pick(rng) % n;
    if (t[0] == t[1] || t[0] == t[2] || t[1] == t[2]) continue;
    const Vec3 centres[3] = {c.x[t[0]], c.x[t[1]], c.x[t[2]]};
    const long bar = static_cast<long>(c.touching.size());
    const double d[3] = {c.radius[t[0]] + r - delta(bar), c.radius[t[1]] + r - delta(bar + 1),
                         c.radius[t[2]] + r - delta(bar + 2)};
    Vec3 centroid{0, 0, 0};
    for (const auto& p : c.x) centroid = stiffness::add(centroid, stiffness::scale(1.0 / n, p));
    Vec3 y;
    if (!trilaterate(centres, d, centroid, y)) continue;
    bool clear = true;
    for (long q = 0; q < n; ++q)
      if (q != t[0] && q != t[1] && q != t[2] && norm(stiffness::sub(y, c.x[q])) < c.radius[q] + r + 0.05)
        clear = false;
    if (!clear) continue;
    c.x.push_back(y);
    c.radius.push_back(r);
    for (long v : t) c.touching.emplace_back(v, n);
  }
  return c;
}

// The contacts, with their standing forces: f_n = k_n (R_i + R_j - r), and a
// random tangential force at `shear` of the cone (0: none).
std::vector<NetworkContact> contacts_of(const Cluster& c, double tangential_stiffness, double shear,
                                        unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  std::vector<NetworkContact> out;
  for (const auto& [j, i] : c.touching) {
    const Vec3 branch = stiffness::sub(c.x[i], c.x[j]);
    NetworkContact nc;
    nc.i = i;
    nc.j = j;
    auto& s = nc.state;
    s.r = norm(branch);
    s.n = stiffness::scale(1 / s.r, branch);
    s.ri = c.radius[i];
    s.rj = c.radius[j];
    s.f_normal = shear > 0 ? kn * (s.ri + s.rj - s.r) : 0.0;  // unstressed: exactly 0
    const Vec3 t = stiffness::project(s.n, Vec3{g(rng), g(rng), g(rng)});
    s.f_tangential = stiffness::scale(shear * mu * s.f_normal / norm(t), t);
    s.kn = kn;
    s.kt = tangential_stiffness;
    s.wall = false;
    out.push_back(nc);
  }
  return out;
}

Vec3 centroid(const Cluster& c) {
  Vec3 m{0, 0, 0};
  for (const auto& p : c.x) m = stiffness::add(m, stiffness::scale(1.0 / c.size(), p));
  return m;
}

// The six rigid modes: translations along e_a, and rotations about e_a
// through the centroid with every spin equal to the body's.
Eigen::VectorXd rigid_mode(const Cluster& c, int mode) {
  Eigen::VectorXd u = Eigen::VectorXd::Zero(6 * c.size());
  Vec3 e{0, 0, 0};
  e[mode % 3] = 1;
  const Vec3 o = centroid(c);
  for (long p = 0; p < c.size(); ++p) {
    const Vec3 t = mode < 3 ? e : stiffness::cross(e, stiffness::sub(c.x[p], o));
    for (int a = 0; a < 3; ++a) {
      u[6 * p + a] = t[a];
      if (mode >= 3) u[6 * p + 3 + a] = e[a];
    }
  }
  return u;
}

Eigen::VectorXd symmetric_eigenvalues(const Eigen::MatrixXd& k) {
  const Eigen::MatrixXd s = 0.5 * (k + k.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(s, Eigen::EigenvaluesOnly);
  EXPECT_EQ(eig.info(), Eigen::Success);
  return eig.eigenvalues();  // ascending
}

long count_below(const Eigen::VectorXd& v, double limit) {
  return static_cast<long>((v.array().abs() < limit).count());
}

// The smallest |eigenvalue| above `limit`.
double first_above(const Eigen::VectorXd& v, double limit) {
  double m = INFINITY;
  for (double x : v)
    if (std::fabs(x) >= limit) m = std::min(m, std::fabs(x));
  return m;
}

constexpr int spheres = 8;
// Round-off of an unstressed K: entries ~k_n, the just-touching distances
// r = R_i + R_j to 1e-16 d; 1e-9 k_n leaves six orders for the sums.
constexpr double zero = 1e-9 * kn;

}  // namespace

TEST(ClusterNullSpace, ClusterIsFreeAndJustTouching) {
  const Cluster c = build_cluster(spheres, 3, [](long) { return 0.0; });
  ASSERT_EQ(c.size(), spheres);
  EXPECT_EQ(c.touching.size(), 18u);
  for (long i = 0; i < c.size(); ++i)
    for (long j = 0; j < i; ++j) {
      const double gap = norm(stiffness::sub(c.x[i], c.x[j])) - c.radius[i] - c.radius[j];
      bool listed = false;
      for (const auto& t : c.touching) listed |= (t.first == j && t.second == i);
      if (listed)
        EXPECT_NEAR(gap, 0, 1e-14);
      else
        EXPECT_GT(gap, 0.05);
    }
}

TEST(ClusterNullSpace, RigidModesOfAStickingClusterCostNothing) {
  const Cluster c = build_cluster(spheres, 3, [](long) { return 0.0; });
  const Eigen::MatrixXd k(network_stiffness(c.size(), contacts_of(c, kt, 0, 5)));
  double worst = 0;
  for (int mode = 0; mode < 6; ++mode) {
    const Eigen::VectorXd u = rigid_mode(c, mode);
    const double r = (k * u).cwiseAbs().maxCoeff() / u.cwiseAbs().maxCoeff();
    worst = std::max(worst, r);
    EXPECT_LT(r, zero) << "mode " << mode;
  }
  EXPECT_LT((k - k.transpose()).cwiseAbs().maxCoeff(), zero);  // no standing forces: symmetric
  const Eigen::VectorXd lambda = symmetric_eigenvalues(k);
  const double seventh = first_above(lambda, zero);
  std::printf("sticking cluster of %ld: |K m| <= %.2e k_n for the rigid modes; %ld |eigenvalues| < 1e-9 k_n "
              "(largest %.2e k_n), the 7th %.3e k_n, lowest %.2e k_n\n",
              c.size(), worst / kn, count_below(lambda, zero), lambda.cwiseAbs().minCoeff() / kn, seventh / kn,
              lambda.minCoeff() / kn);
  EXPECT_EQ(count_below(lambda, zero), 6);
  EXPECT_GT(seventh, 1e-3 * kn);
  EXPECT_GT(lambda.minCoeff(), -zero);  // no negative stiffness without standing forces
  // The six zero modes are the rigid ones: they lie in the span of the modes.
  Eigen::MatrixXd modes(6 * c.size(), 6);
  for (int mode = 0; mode < 6; ++mode) modes.col(mode) = rigid_mode(c, mode);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (k + k.transpose()));
  const Eigen::MatrixXd null = eig.eigenvectors().leftCols(6);
  const Eigen::MatrixXd q = modes.householderQr().householderQ() * Eigen::MatrixXd::Identity(6 * c.size(), 6);
  EXPECT_LT((null - q * (q.transpose() * null)).norm(), 1e-8);
}

TEST(ClusterNullSpace, AFrictionlessClusterAddsItsFreeSpins) {
  const Cluster c = build_cluster(spheres, 3, [](long) { return 0.0; });
  const Eigen::MatrixXd k(network_stiffness(c.size(), contacts_of(c, 0.0, 0, 5)));
  for (int mode = 0; mode < 6; ++mode) EXPECT_LT((k * rigid_mode(c, mode)).cwiseAbs().maxCoeff(), zero);
  // Every spin alone is free: the rotation rows and columns are empty.
  for (long p = 0; p < c.size(); ++p)
    for (int a = 3; a < 6; ++a) {
      EXPECT_EQ(k.col(6 * p + a).cwiseAbs().maxCoeff(), 0.0);
      EXPECT_EQ(k.row(6 * p + a).cwiseAbs().maxCoeff(), 0.0);
    }
  const Eigen::VectorXd lambda = symmetric_eigenvalues(k);
  const long zeros = count_below(lambda, zero);
  std::printf("frictionless cluster of %ld: %ld zero modes (6 rigid + %ld spins), the next %.3e k_n\n",
              c.size(), zeros, zeros - 6, first_above(lambda, zero) / kn);
  EXPECT_EQ(zeros, 6 + 3 * c.size());
  EXPECT_GT(first_above(lambda, zero), 1e-3 * kn);
}

TEST(ClusterNullSpace, OverlapsBreakObjectivityAtOrderDeltaOverD) {
  // With overlaps delta and tangential forces (not an equilibrium: see the
  // top), a rigid rotation by theta should turn every standing force and
  // torque with it: -K u = theta x (F_i, T_i). The LAMMPS law misses that at
  // O(delta/d), in two ways: its rotation term uses the radii, not the
  // contact distances, so the spins shear a contact by
  // (r - R_i - R_j) theta x n = -delta theta x n; and the history is
  // projected onto the new tangent plane, not turned, so a twist about n
  // leaves F_t where it was. Per contact the miss is the force
  //   nu = k_t delta theta x n - (theta . n) n x F_t
  // on i (-nu on j) with the torques -R_i n x nu, -R_j n x nu; the check
  // is that K holds exactly this, and that it is a finite part of k_n delta.
  // Translations stay exact.
  const auto residuals = [&](double delta0) {
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> spread(0.5, 1.5);
    std::vector<double> delta(64);
    for (double& d : delta) d = delta0 * spread(rng);
    const Cluster c = build_cluster(spheres, 3, [&](long bar) { return delta[bar]; });
    const auto contacts = contacts_of(c, kt, 0.8, 5);
    const Eigen::MatrixXd k(network_stiffness(c.size(), contacts));
    // Standing loads per particle.
    std::vector<Vec3> f(c.size(), Vec3{0, 0, 0}), t(c.size(), Vec3{0, 0, 0});
    for (const auto& nc : contacts) {
      const Vec3 fi = stiffness::add(stiffness::scale(nc.state.f_normal, nc.state.n), nc.state.f_tangential);
      const Vec3 lever = stiffness::cross(nc.state.n, nc.state.f_tangential);
      f[nc.i] = stiffness::add(f[nc.i], fi);
      f[nc.j] = stiffness::sub(f[nc.j], fi);
      t[nc.i] = stiffness::sub(t[nc.i], stiffness::scale(nc.state.ri, lever));
      t[nc.j] = stiffness::sub(t[nc.j], stiffness::scale(nc.state.rj, lever));
    }
    double translation = 0, miss = 0, turned = 0, unexplained = 0;
    for (int mode = 0; mode < 6; ++mode) {
      const Eigen::VectorXd ku = k * rigid_mode(c, mode);
      if (mode < 3) {
        translation = std::max(translation, ku.cwiseAbs().maxCoeff());
        continue;
      }
      Vec3 e{0, 0, 0};
      e[mode % 3] = 1;
      Eigen::VectorXd objective(6 * c.size()), nu = Eigen::VectorXd::Zero(6 * c.size());
      for (long p = 0; p < c.size(); ++p) {
        const Vec3 df = stiffness::cross(e, f[p]), dt = stiffness::cross(e, t[p]);
        for (int a = 0; a < 3; ++a) objective[6 * p + a] = df[a], objective[6 * p + 3 + a] = dt[a];
      }
      for (const auto& nc : contacts) {
        const auto& s = nc.state;
        const Vec3 v = stiffness::sub(stiffness::scale(kt * (s.ri + s.rj - s.r), stiffness::cross(e, s.n)),
                                    stiffness::scale(stiffness::dot(e, s.n), stiffness::cross(s.n, s.f_tangential)));
        const Vec3 lever = stiffness::cross(s.n, v);
        for (int a = 0; a < 3; ++a) {
          nu[6 * nc.i + a] += v[a];
          nu[6 * nc.j + a] -= v[a];
          nu[6 * nc.i + 3 + a] -= s.ri * lever[a];
          nu[6 * nc.j + 3 + a] -= s.rj * lever[a];
        }
      }
      // -K u = objective + nu.
      miss = std::max(miss, (ku + objective).cwiseAbs().maxCoeff());
      unexplained = std::max(unexplained, (ku + objective + nu).cwiseAbs().maxCoeff());
      turned = std::max(turned, objective.cwiseAbs().maxCoeff());
    }
    Eigen::VectorXd lambda = symmetric_eigenvalues(k).cwiseAbs();
    std::sort(lambda.data(), lambda.data() + lambda.size());
    std::printf("overlaps %.0e: |K t| %.1e; rotations turn the loads by %.3e mg/d and miss that by %.3e "
                "(%.3f k_n delta), of which %.1e is not the LAMMPS law's delta and twist terms; "
                "|eigenvalues| of the symmetric part: 3 below %.0e, then %.2e, %.2e, %.2e, then %.3e k_n\n",
                delta0, translation, turned, miss, miss / (kn * delta0), unexplained, zero / kn, lambda[3] / kn,
                lambda[4] / kn, lambda[5] / kn, lambda[6] / kn);
    EXPECT_LT(translation, zero);
    EXPECT_LT(unexplained, 1e-9 * turned);
    // The translations are null on both sides (K^T too: Newton's third law);
    // the rotations cost O(k_n delta), the deformations O(k_n).
    EXPECT_LT(lambda[2], zero);
    EXPECT_GT(lambda[3], 1e-2 * kn * delta0);
    EXPECT_LT(lambda[5], 10 * kn * delta0);
    EXPECT_GT(lambda[6], 1e-2 * kn);
    return miss;
  };
  const double coarse = residuals(1e-3), fine = residuals(1e-4);
  // Not hidden: the miss is a finite fraction of k_n delta, and linear in delta.
  EXPECT_GT(coarse, 0.1 * kn * 1e-3);
  EXPECT_NEAR(coarse / fine, 10.0, 0.1);
}
