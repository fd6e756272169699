// Momentum balance of the coarse-grained stress (docs/model.md §6).
//
// For any contact forces, r_ij . grad psi_ij = phi(r - x_j) - phi(r - x_i),
// so div sigma (compression positive, d_b sigma_ab) equals minus the
// coarse-grained net contact force: d_b sigma_ab = -sum_i phi(r - x_i) F^c_i,a.
// In a static packing F^c_i = -(m_i g + F^ext_i), so div sigma is the weight
// density plus the applied force density. Checked here by central
// differences on a fine lattice, away from the walls.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "dem/cg/coarse_grain.hpp"
#include "dem/cg/kernel.hpp"
#include "tests/cg/synthetic.hpp"

namespace cvd::cg {
namespace {

// Central-difference divergence at the interior nodes of a 3D lattice of
// spacing h: returns, for node (i, j, k), d_b sigma_ab.
std::array<double, 3> divergence(const Fields& f, const Lattice& L, int i, int j, int k, double h) {
  auto at = [&](int a, int b, int c) {
    return static_cast<std::size_t>(a) + static_cast<std::size_t>(L.n[0]) *
                                             (static_cast<std::size_t>(b) + static_cast<std::size_t>(L.n[1]) * c);
  };
  const std::size_t xp = at(i + 1, j, k), xm = at(i - 1, j, k), yp = at(i, j + 1, k), ym = at(i, j - 1, k),
                    zp = at(i, j, k + 1), zm = at(i, j, k - 1);
  std::array<double, 3> d{};
  for (int a = 0; a < 3; ++a)
    d[a] = (f.contact[9 * xp + 3 * a + 0] - f.contact[9 * xm + 3 * a + 0] +
            f.contact[9 * yp + 3 * a + 1] - f.contact[9 * ym + 3 * a + 1] +
            f.contact[9 * zp + 3 * a + 2] - f.contact[9 * zm + 3 * a + 2]) /
           (2 * h);
  return d;
}

// Sum of phi(r - x_i) F_i over particles.
std::array<double, 3> smeared(const Kernel& k, const dem::Snapshot& s, const std::vector<Vec3>& F, const Vec3& r) {
  std::array<double, 3> out{};
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double w = point_weight(k, {r[0] - s.position[i][0], r[1] - s.position[i][1], r[2] - s.position[i][2]});
    for (int a = 0; a < 3; ++a) out[a] += w * F[i][a];
  }
  return out;
}

// The identity on a random, non-central force network (every component of
// the tensor, the antisymmetric part included). A wide cutoff makes the
// truncation jump negligible; the central differences then err by O(h^2).
TEST(MomentumBalance, DivergenceEqualsMinusSmearedContactForce) {
  std::vector<Vec3> net;
  const dem::Snapshot s = test::fcc_random_network(5, 5, 5, 7, &net);
  CgOptions opt;
  opt.omega = 1.0;
  opt.cutoff = 6.0;
  const Kernel k = make_kernel(opt.omega, opt.cutoff);
  const double h = 5e-4;
  const Vec3 centre{3.3, 3.6, 3.9};
  double worst = 0, scale = 0;
  for (int probe = 0; probe < 3; ++probe) {
    const Vec3 c{centre[0] + 0.37 * probe, centre[1] - 0.21 * probe, centre[2] + 0.13 * probe};
    const Lattice L = box_lattice({c[0] - h, c[1] - h, c[2] - h}, {c[0] + h, c[1] + h, c[2] + h}, h);
    ASSERT_EQ(L.size(), 27u);
    const Fields f = coarse_grain(s, Samples::of(L), opt);
    const auto div = divergence(f, L, 1, 1, 1, h);
    const auto rhs = smeared(k, s, net, c);
    for (int a = 0; a < 3; ++a) {
      worst = std::max(worst, std::abs(div[a] + rhs[a]));
      scale = std::max(scale, std::abs(rhs[a]));
    }
  }
  std::cout << "[ measured ] |div sigma + smeared F| / |F| = " << worst / scale << "\n";
  EXPECT_GT(scale, 0.1);
  EXPECT_LT(worst, 1e-6 * scale) << "worst " << worst << " scale " << scale;
}

// A settled packing under gravity and a point load: columns in exact
// statics. In the bulk div sigma = rho g + applied force density with
// g = (0, 0, -1), the density coming from the same kernel. The default
// cutoff (3 omega) is used: the kernel jumps at the cutoff sphere (by about
// 1e-4 of its peak), which a difference straddling it would see; the probes
// here straddle none, so the O(h^2) error of the differences is what is left.
TEST(MomentumBalance, SettledColumnsUnderGravityAndLoad) {
  int top = -1;
  const double load = 5.0;
  const dem::Snapshot s = test::column_array(9, 9, 10, load, &top);
  CgOptions opt;  // omega 1, cutoff 3
  opt.density = true;
  const Kernel k = make_kernel(opt.omega, opt.cutoff);
  std::vector<Vec3> external(s.size(), Vec3{0, 0, -1.0});
  external[static_cast<std::size_t>(top)][2] -= load;
  const double h = 1e-3;
  double worst = 0, scale = 0;
  for (const Vec3 c : {Vec3{0.1, 0.2, 4.3}, Vec3{0.4, -0.3, 7.7}, Vec3{-0.2, 0.25, 9.1}, Vec3{0.3, 0.1, 5.0}}) {
    const Lattice L = box_lattice({c[0] - h, c[1] - h, c[2] - h}, {c[0] + h, c[1] + h, c[2] + h}, h);
    const Fields f = coarse_grain(s, Samples::of(L), opt);
    const auto div = divergence(f, L, 1, 1, 1, h);
    const auto rhs = smeared(k, s, external, c);
    // The weight density is the coarse-grained density times g.
    EXPECT_NEAR(f.density[13] * -1.0, smeared(k, s, std::vector<Vec3>(s.size(), Vec3{0, 0, -1.0}), c)[2], 1e-12);
    for (int a = 0; a < 3; ++a) {
      worst = std::max(worst, std::abs(div[a] - rhs[a]));
      scale = std::max(scale, std::abs(rhs[a]));
    }
  }
  std::cout << "[ measured ] |div sigma - rho g - f_app| / max = " << worst / scale << "\n";
  EXPECT_GT(scale, 1.0);
  EXPECT_LT(worst, 1e-5 * scale) << "worst " << worst << " scale " << scale;
}

// Plane integrals of sigma_zz. With a narrow kernel (cutoff radius 0.45 d
// below the half spacing of the layers) a plane midway between two layers
// sees each crossing contact whole: the integral is exactly the force
// carried across the plane, the weight above it plus the load.
TEST(PlaneIntegral, EqualsForceCarriedAcrossPlane) {
  const double load = 3.0;
  const int nx = 6, ny = 5, layers = 8;
  const dem::Snapshot s = test::column_array(nx, ny, layers, load);
  CgOptions opt;
  opt.omega = 0.15;
  opt.cutoff = 3.0;
  for (int below = 1; below < layers; below += 3) {
    const double z = below;  // contact points of the layer below/above interface
    const double half = 0.5 * nx + 0.5, halfy = 0.5 * ny + 0.5, h = 0.0125;
    const Grid g = horizontal_plane("z", z, 2 * half, 2 * halfy, h);
    const Fields f = coarse_grain(s, Samples::of(lattice_of(g)), opt);
    double integral = 0;
    for (int j = 0; j < g.nv; ++j)
      for (int i = 0; i < g.nu; ++i) {
        const double wi = (i == 0 || i == g.nu - 1) ? 0.5 : 1.0, wj = (j == 0 || j == g.nv - 1) ? 0.5 : 1.0;
        integral += wi * wj * f.stress(static_cast<std::size_t>(i + g.nu * j))[2];
      }
    integral *= g.du[0] * g.dv[1];
    const double carried = nx * ny * (layers - below) + load;
    std::cout.precision(12);
    std::cout << "[ measured ] plane z = " << z << ": integral " << integral << " carried " << carried << "\n";
    EXPECT_NEAR(integral, carried, 1e-5 * carried) << "plane z = " << z;
  }
}

// Structured and point-list evaluation give the same numbers, and the
// result does not depend on the number of threads.
TEST(Engine, PointListsMatchLatticesAndThreadsAreDeterministic) {
  const dem::Snapshot s = test::fcc_random_network(4, 4, 3, 3);
  CgOptions opt;
  opt.kinetic = opt.density = true;
  const Lattice L = box_lattice({-1, -1, 0}, {6, 6, 5}, 0.35);
  std::vector<Vec3> pts;
  for (std::size_t i = 0; i < L.size(); ++i) pts.push_back(L.point(i));
  opt.threads = 1;
  const Fields a = coarse_grain(s, Samples::of(L), opt);
  opt.threads = 2;
  const Fields b = coarse_grain(s, Samples::of(L), opt);
  const Fields c = coarse_grain(s, Samples::of(pts), opt);
  ASSERT_EQ(a.contact.size(), c.contact.size());
  double peak = 0;
  for (double v : a.contact) peak = std::max(peak, std::abs(v));
  EXPECT_GT(peak, 0.5);
  for (std::size_t i = 0; i < a.contact.size(); ++i) {
    EXPECT_EQ(a.contact[i], b.contact[i]);
    EXPECT_NEAR(a.contact[i], c.contact[i], 1e-13 * peak);
  }
  // A brute-force sum at a few points: every contact, no index ranges.
  const Kernel k = make_kernel(opt.omega, opt.cutoff);
  for (std::size_t i : {std::size_t{0}, L.size() / 3, L.size() / 2, L.size() - 1}) {
    const Vec3 r = L.point(i);
    std::array<double, 9> sum{};
    for (const auto& ct : s.contacts) {
      const auto& x = s.position[static_cast<std::size_t>(ct.i)];
      const double w = line_weight(k, {r[0] - x[0], r[1] - x[1], r[2] - x[2]}, ct.branch);
      for (int q = 0; q < 9; ++q) sum[q] += w * ct.force[q / 3] * ct.branch[q % 3];
    }
    for (int q = 0; q < 9; ++q) EXPECT_NEAR(a.contact[9 * i + q], sum[q], 1e-13 * peak);
  }
}

// Particles at rest contribute no kinetic stress; a uniformly moving block
// neither (the streaming velocity is removed); the density integrates to the mass.
TEST(Engine, KineticStressAndDensity) {
  dem::Snapshot s = test::fcc_random_network(3, 3, 3, 5);
  for (auto& v : s.velocity) v = {0.3, -0.1, 0.2};
  CgOptions opt;
  opt.kinetic = opt.density = true;
  const Lattice L = box_lattice({-4, -4, -3.5}, {8.5, 8.5, 8.5}, 0.25);
  const Fields f = coarse_grain(s, Samples::of(L), opt);
  double mass = 0, kin = 0;
  for (std::size_t i = 0; i < f.n; ++i) {
    mass += f.density[i];
    for (int c = 0; c < 6; ++c) kin = std::max(kin, std::abs(f.kinetic[6 * i + c]));
  }
  mass *= 0.25 * 0.25 * 0.25 * (12.5 / 0.25) / 50 * (12.5 / 0.25) / 50 * (12.0 / 0.25) / 48;
  EXPECT_NEAR(mass, static_cast<double>(s.size()), 1e-4 * s.size());
  EXPECT_LT(kin, 1e-12);
  // One particle moving alone: m v v phi exactly.
  dem::Snapshot one;
  test::add_particle(one, {0, 0, 0});
  one.velocity[0] = {1.0, 2.0, 0};
  const Fields g = coarse_grain(one, Samples::of(std::vector<Vec3>{{0.3, 0.1, 0.2}}), opt);
  // Alone, the particle is the stream: no velocity fluctuation.
  EXPECT_NEAR(g.kinetic[3], 0.0, 1e-15);
  // Two particles moving oppositely at one point: p = 0, sigma^k = sum m v v phi.
  test::add_particle(one, {0.5, 0, 0});
  one.velocity[1] = {-1.0, -2.0, 0};
  const Fields h = coarse_grain(one, Samples::of(std::vector<Vec3>{{0.25, 0, 0}}), opt);
  const Kernel k = make_kernel(1, 3);
  EXPECT_NEAR(h.kinetic[3], 2 * 2.0 * point_weight(k, {0.25, 0, 0}), 1e-14);
}

}  // namespace
}  // namespace cvd::cg
