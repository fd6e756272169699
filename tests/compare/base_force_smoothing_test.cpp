// The base-force map's kernel applied to the continuum partners
// (compare/base_force_smoothing.hpp): against the DEM's own base-force map
// code (dem/cg/wall_force.cpp) on the same point forces, closed forms, a
// brute-force point-force quadrature, and the integral = total force.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>
#include <stdexcept>

#include "compare/base_force_smoothing.hpp"
#include "compare/boussinesq.hpp"
#include "dem/cg/grid.hpp"
#include "dem/cg/wall_force.hpp"

namespace {
using namespace cvd::compare;

constexpr double pi = 3.14159265358979323846;

ScalarMap grid_points(double lx, double ly, double h) {
  ScalarMap m;
  const int nx = static_cast<int>(std::lround(lx / h)), ny = static_cast<int>(std::lround(ly / h));
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      m.x.push_back(-0.5 * lx + i * lx / nx);
      m.y.push_back(-0.5 * ly + j * ly / ny);
      m.value.push_back(0);
    }
  return m;
}

// Trapezoid integral over a full grid from grid_points.
double trapezoid(const ScalarMap& m, double lx, double ly, double h) {
  const int nx = static_cast<int>(std::lround(lx / h)), ny = static_cast<int>(std::lround(ly / h));
  const double hx = lx / nx, hy = ly / ny;
  double s = 0;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i)
      s += m.value[static_cast<std::size_t>(i + (nx + 1) * j)] * hx * (i == 0 || i == nx ? 0.5 : 1) * hy *
           (j == 0 || j == ny ? 0.5 : 1);
  return s;
}

PlaneKernel kernel_for(double lx, double ly, double omega, double cutoff) {
  return {omega, cutoff, -0.5 * lx, 0.5 * lx, -0.5 * ly, 0.5 * ly};
}

// Random point forces, several near the edges and corners (where the images matter).
PointForces random_forces(double lx, double ly, int n, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> ux(-0.5 * lx, 0.5 * lx), uy(-0.5 * ly, 0.5 * ly), uf(0.1, 1.0);
  PointForces p;
  for (int k = 0; k < n; ++k) p.x.push_back(ux(gen)), p.y.push_back(uy(gen)), p.f.push_back(uf(gen));
  for (double x : {-0.5 * lx + 0.1, 0.5 * lx - 0.3})
    for (double y : {-0.5 * ly + 0.2, 0.5 * ly - 0.05}) p.x.push_back(x), p.y.push_back(y), p.f.push_back(0.7);
  return p;
}

TEST(BaseForceSmoothing, PointForcesGiveTheDemBaseForceMapItself) {
  // The same forces as wall contacts on the base, through the DEM's map code.
  const double lx = 10.19, ly = 8.3, omega = 1, cutoff = 3;
  const PointForces p = random_forces(lx, ly, 60, 7);
  cvd::dem::Snapshot s;
  for (std::size_t n = 0; n < p.size(); ++n) {
    cvd::dem::WallContact c;
    c.wall = 0;
    c.point = {p.x[n], p.y[n], 0};
    c.force = {0, 0, p.f[n]};
    s.wall_contacts.push_back(c);
  }
  const cvd::cg::Grid plane = cvd::cg::horizontal_plane("base", 0, lx, ly, 0.25);
  const cvd::cg::WallMap dem = cvd::cg::wall_force_map(s, 0, plane, omega, cutoff, 1);
  ScalarMap points;
  for (const auto& q : plane.points()) points.x.push_back(q[0]), points.y.push_back(q[1]), points.value.push_back(0);
  const ScalarMap ours = smooth_point_forces(points, p, kernel_for(lx, ly, omega, cutoff));
  double peak = 0, worst = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    peak = std::max(peak, std::abs(dem.smoothed[i][2]));
    worst = std::max(worst, std::abs(ours.value[i] - dem.smoothed[i][2]));
  }
  EXPECT_GT(peak, 0.1);
  EXPECT_LT(worst, 1e-12 * peak);
}

// The fixed operator (a fit's base nodes, solve after solve): two sets of
// forces on the same positions, each against the DEM's map code.
TEST(BaseForceSmoothing, FixedOperatorGivesTheDemMapForEachSetOfForces) {
  const double lx = 10.19, ly = 8.3, omega = 1, cutoff = 3;
  const PointForces first = random_forces(lx, ly, 60, 7);
  PointForces second = first;  // the same positions, other forces
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> uf(-1.0, 1.0);
  for (double& f : second.f) f = uf(gen);
  const cvd::cg::Grid plane = cvd::cg::horizontal_plane("base", 0, lx, ly, 0.25);
  ScalarMap points;
  for (const auto& q : plane.points()) points.x.push_back(q[0]), points.y.push_back(q[1]), points.value.push_back(0);
  const PointForceSmoothing op(points, first.x, first.y, kernel_for(lx, ly, omega, cutoff));
  EXPECT_GT(op.weights(), points.size());
  for (const PointForces* p : std::vector<const PointForces*>{&first, &second}) {
    cvd::dem::Snapshot s;
    for (std::size_t n = 0; n < p->size(); ++n) {
      cvd::dem::WallContact c;
      c.wall = 0;
      c.point = {p->x[n], p->y[n], 0};
      c.force = {0, 0, p->f[n]};
      s.wall_contacts.push_back(c);
    }
    const cvd::cg::WallMap dem = cvd::cg::wall_force_map(s, 0, plane, omega, cutoff, 1);
    const std::vector<double> ours = op.apply(p->f);
    const ScalarMap direct = smooth_point_forces(points, *p, kernel_for(lx, ly, omega, cutoff));
    double peak = 0, worst = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      peak = std::max(peak, std::abs(dem.smoothed[i][2]));
      worst = std::max(worst, std::abs(ours[i] - dem.smoothed[i][2]));
      EXPECT_EQ(ours[i], direct.value[i]) << "point " << i;  // the same sum in the same order
    }
    EXPECT_GT(peak, 0.1);
    EXPECT_LT(worst, 1e-12 * peak);
  }
  EXPECT_THROW(op.apply(std::vector<double>(3, 1.0)), std::invalid_argument);
}

TEST(BaseForceSmoothing, PointForceMapIntegratesToTheTotalForce) {
  const double lx = 10, ly = 9, h = 0.25;
  const PointForces p = random_forces(lx, ly, 40, 3);
  double total = 0;
  for (double f : p.f) total += f;
  const ScalarMap m = smooth_point_forces(grid_points(lx, ly, h), p, kernel_for(lx, ly, 1, 3));
  // The images make the map's normal derivative vanish at the edges, so the
  // trapezoid rule is far better than O(h^2) here.
  EXPECT_NEAR(trapezoid(m, lx, ly, h) / total, 1.0, 1e-6);
}

TEST(BaseForceSmoothing, ConstantFieldStaysConstantUpToTheWallsAndCorners) {
  const double lx = 8, ly = 7;
  const ScalarMap m = smooth_base_field(grid_points(lx, ly, 0.5), [](double, double) { return 2.5; },
                                        kernel_for(lx, ly, 1, 3));
  for (double v : m.value) EXPECT_NEAR(v, 2.5, 1e-12);
}

TEST(BaseForceSmoothing, GaussianFieldMatchesTheClosedFormConvolution) {
  // sigma = exp(-r^2/s^2) in a box far wider than both: the convolution with
  // the (nearly untruncated, c = 6) kernel is s^2/(s^2+w^2) exp(-r^2/(s^2+w^2)).
  const double lx = 30, s = 1.5, w = 0.8, c = 6;
  ScalarMap pts;
  for (double x : {0.0, 0.7, 2.1, 3.9}) pts.x.push_back(x), pts.y.push_back(0.4 * x - 0.3), pts.value.push_back(0);
  const ScalarMap m = smooth_base_field(
      pts, [&](double x, double y) { return std::exp(-(x * x + y * y) / (s * s)); }, kernel_for(lx, lx, w, c), 48,
      128);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double r2 = pts.x[i] * pts.x[i] + pts.y[i] * pts.y[i], a = s * s + w * w;
    const double exact = s * s / a * std::exp(-r2 / a) / (1 - std::exp(-c * c));
    EXPECT_NEAR(m.value[i], exact, 1e-10) << i;
  }
}

TEST(BaseForceSmoothing, FieldMatchesItsFinePointForceDiscretisation) {
  // The DEM's operation applied literally to a base stress: point
  // forces sigma(x) dA on a fine midpoint grid (h = 0.02 d), summed with the
  // kernel. The polar quadrature must agree, at the walls and corners too.
  const double lx = 10.19, ly = 10.19, depth = 9.69;
  // Boussinesq's sigma_zz at the demo's depth: still 0.2 of its peak at the walls.
  const double peak = boussinesq_szz(1.0, 0, depth);
  auto sigma = [&](double x, double y) { return boussinesq_szz(1.0, std::hypot(x, y), depth); };
  ScalarMap pts;
  for (double x : {0.0, 1.3, 4.0, 5.095})
    for (double y : {0.0, -2.7, 5.095}) pts.x.push_back(x), pts.y.push_back(y), pts.value.push_back(0);
  const PlaneKernel k = kernel_for(lx, ly, 1, 3);
  PointForces fine;
  const int n = 510;  // h = lx / n ~ 0.02
  const double hx = lx / n, hy = ly / n;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = -0.5 * lx + (i + 0.5) * hx, y = -0.5 * ly + (j + 0.5) * hy;
      fine.x.push_back(x), fine.y.push_back(y), fine.f.push_back(sigma(x, y) * hx * hy);
    }
  const ScalarMap brute = smooth_point_forces(pts, fine, k);
  const ScalarMap polar = smooth_base_field(pts, sigma, k);
  for (std::size_t i = 0; i < pts.size(); ++i)
    EXPECT_NEAR(polar.value[i], brute.value[i], 3e-5 * peak) << pts.x[i] << "," << pts.y[i];
  // Smoothing matters here (else the test could pass on the point field).
  EXPECT_GT(std::abs(polar.value[0] - sigma(0, 0)), 0.01 * peak);
}

}  // namespace

namespace {
// An axisymmetric base stress through the radial route (a table of the disc
// average along the x axis where no image is taken) against the direct
// quadrature at every point, inside and at the walls: they differ by the
// table's 4-point interpolation alone, ~ (step/depth)^4 of the peak, which
// halving the step cuts 16-fold (the rotated angular rule adds only
// round-off).
TEST(BaseForceSmoothing, RadialFieldThroughItsTableMatchesTheDirectAverage) {
  const double lx = 14.3, ly = 12.19;
  const PlaneKernel k = kernel_for(lx, ly, 1, 3);
  const ScalarMap pts = grid_points(lx, ly, 0.1);
  std::size_t inside = 0;
  for (std::size_t i = 0; i < pts.size(); ++i)
    inside += std::abs(pts.x[i]) + 3 <= 0.5 * lx && std::abs(pts.y[i]) + 3 <= 0.5 * ly;
  EXPECT_GT(inside, pts.size() / 4);  // the table serves many points
  for (double depth : {3.5, 9.69}) {
    auto sigma = [&](double r) { return boussinesq_szz(1.0, r, depth); };
    const ScalarMap direct = smooth_base_field(pts, [&](double x, double y) { return sigma(std::hypot(x, y)); }, k);
    const double peak = boussinesq_szz(1.0, 0, depth);
    double worst[2] = {0, 0};
    for (int n = 0; n < 2; ++n) {
      const ScalarMap radial = smooth_radial_base_field(pts, sigma, k, 16, 96, n == 0 ? 0.01 : 0.005);
      for (std::size_t i = 0; i < pts.size(); ++i)
        worst[n] = std::max(worst[n], std::abs(radial.value[i] - direct.value[i]) / peak);
    }
    EXPECT_LT(worst[0], 4 * std::pow(0.01 / depth, 4)) << depth;
    EXPECT_LT(worst[1], worst[0] / 8) << depth << ": " << worst[0] << " " << worst[1];
    std::cout << "depth " << depth << ": largest difference / peak " << worst[0] << " (step 0.01), " << worst[1]
              << " (step 0.005)\n";
  }
}
}  // namespace
