// The 3-D kernel average of a continuum field sampled on planes
// (compare/map_smoothing.hpp), which sets FEM maps beside the DEM's
// coarse-grained ones: against the closed-form coarse-grained Boussinesq over
// the slab 0 < z < H (compare/smoothed.hpp, slab_smoothed_transform), on the
// base plane (where half the kernel lies below the material) and inside; and
// the renormalisation of the truncated kernel on a constant field.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "compare/boussinesq.hpp"
#include "compare/layer.hpp"
#include "compare/quadrature.hpp"
#include "compare/radial_table.hpp"
#include "compare/map_smoothing.hpp"
#include "compare/smoothed.hpp"

namespace cvd::compare {
namespace {

UniformGrid square_grid(double half_width, double h) {
  UniformGrid g;
  g.nx = g.ny = static_cast<int>(std::lround(2 * half_width / h)) + 1;
  g.x0 = g.y0 = -half_width;
  g.hx = g.hy = h;
  return g;
}

template <class F>
std::vector<std::vector<double>> planes_of(const UniformGrid& g, const DepthNodes& d, F field) {
  std::vector<std::vector<double>> planes;
  for (double z : d.z) {
    std::vector<double> p;
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) p.push_back(field(g.x0 + i * g.hx, g.y0 + j * g.hy, z));
    planes.push_back(p);
  }
  return planes;
}

double at(const UniformGrid& g, const std::vector<double>& v, double x, double y) {
  const int i = static_cast<int>(std::lround((x - g.x0) / g.hx)), j = static_cast<int>(std::lround((y - g.y0) / g.hy));
  return v[static_cast<std::size_t>(i) + static_cast<std::size_t>(g.nx) * j];
}

// A point force F at height H above the base: sigma_zz of Boussinesq in
// 0 < z < H, averaged with a wide cutoff (c = 5, the truncation is then
// below 1e-10) equals the closed form with the slab, on the base and above.
TEST(KernelAverage, MatchesTheClosedFormCoarseGrainedBoussinesqOverTheSlab) {
  const double H = 8.0, w = 1.0, c = 5.0, F = 1.0;
  const UniformGrid g = square_grid(8.5, 0.25);
  const HalfSpace h{F, 0.3, 1.0};
  SmoothedBoussinesq closed{F, 0.3, w, H};
  for (double z : {0.0, 1.0}) {  // the sphere stays 2 d clear of the load point
    SCOPED_TRACE(z);
    const DepthNodes d = kernel_depth_nodes(z, w, c, 0.0, H, 24);
    const auto avg = kernel_average(g, d, planes_of(g, d, [&](double x, double y, double zz) {
                                      return boussinesq_stress(h, x, y, H - zz).zz;
                                    }), z, w, c);
    const double peak = smoothed_szz(closed, 0, H - z);
    for (double r : {0.0, 1.5, 3.0}) {
      const double expect = smoothed_szz(closed, r, H - z);
      EXPECT_NEAR(at(g, avg, r, 0), expect, 1e-6 * peak) << "r " << r;
      EXPECT_NEAR(at(g, avg, 0, r), expect, 1e-6 * peak) << "r " << r;
    }
    // Not the point field: the kernel changes the base value by several per cent.
    EXPECT_GT(std::abs(at(g, avg, 0, 0) / boussinesq_stress(h, 0, 0, H - z).zz - 1), 0.02);
  }
  // The production rule (16 nodes) is as good at the 1e-4 level.
  const DepthNodes d16 = kernel_depth_nodes(0.0, w, c, 0.0, H);
  EXPECT_EQ(d16.z.size(), 16u);
  const auto avg16 = kernel_average(g, d16, planes_of(g, d16, [&](double x, double y, double zz) {
                                      return boussinesq_stress(h, x, y, H - zz).zz;
                                    }), 0.0, w, c);
  EXPECT_NEAR(at(g, avg16, 0, 0), smoothed_szz(closed, 0, H), 1e-4 * smoothed_szz(closed, 0, H));
}

// With the DEM's cutoff c = 3 the kernel is renormalised over its whole
// sphere: a constant field averages to 1 inside, to 1/2 on the base plane
// (the lower half sees no material), and to 1/8 in a base corner of the
// box (a quarter of the plane, half the depth: the grid ends at the walls).
TEST(KernelAverage, TruncatedKernelIsRenormalisedOverTheWholeSphere) {
  const double w = 1.0, c = 3.0, H = 20.0;
  const UniformGrid g = square_grid(6.0, 0.1);
  for (auto [z, expect_centre] : {std::pair{10.0, 1.0}, std::pair{0.0, 0.5}}) {
    const DepthNodes d = kernel_depth_nodes(z, w, c, 0.0, H);
    const auto avg = kernel_average(g, d, planes_of(g, d, [](double, double, double) { return 1.0; }), z, w, c);
    EXPECT_NEAR(at(g, avg, 0, 0), expect_centre, 2e-4) << z;
    if (z == 0.0) {
      EXPECT_NEAR(at(g, avg, -6, -6), 0.125, 2e-3);
    }
  }
  // A sphere entirely outside the material: no nodes, nothing averaged.
  EXPECT_TRUE(kernel_depth_nodes(-5.0, w, c, 0.0, H).z.empty());
}


// On a wall plane (grid (a, z) from the base up, distances into the box as
// the depth nodes), with c = 3: a constant field averages to 1/2 on the wall
// (the half outside the box sees nothing) and to 1/4 on the wall-base edge.
TEST(KernelAverage, WallPlaneCutsTheKernelAtTheWallAndTheBase) {
  const double w = 1.0, c = 3.0, width = 20.0;
  UniformGrid g;  // a in [-6, 6], z in [0, 12]
  g.x0 = -6.0, g.y0 = 0.0, g.hx = g.hy = 0.1, g.nx = 121, g.ny = 121;
  const DepthNodes d = wall_normal_nodes(w, c, width);
  ASSERT_EQ(d.z.size(), 16u);
  EXPECT_GE(*std::min_element(d.z.begin(), d.z.end()), 0.0);  // nothing outside the box
  const auto avg = kernel_average(g, d, planes_of(g, d, [](double, double, double) { return 1.0; }), 0.0, w, c);
  EXPECT_NEAR(at(g, avg, 0, 6), 0.5, 2e-4);   // on the wall, mid-height
  EXPECT_NEAR(at(g, avg, 0, 0), 0.25, 2e-4);  // the wall-base edge
  EXPECT_NEAR(at(g, avg, -6, 0), 0.125, 2e-3);  // a corner: wall, base and the side wall
  // A narrow box (width 1 < c w): only the material between the walls counts.
  const DepthNodes narrow = wall_normal_nodes(w, c, 1.0);
  const auto avg_narrow =
      kernel_average(g, narrow, planes_of(g, narrow, [](double, double, double) { return 1.0; }), 0.0, w, c);
  EXPECT_NEAR(at(g, avg_narrow, 0, 6), 0.5 * std::erf(1.0), 2e-3);
}

// ---- The finite layer averaged with the same kernel ---------------------
// kernel_average_axisymmetric (radial tables per depth node, grid sums)
// against a brute-force cylindrical quadrature about each point: depth t
// over the part of [-c w, c w] inside the layer, radius rho over the disc,
// angle theta; Gauss-Legendre in t and rho, trapezoid (spectral for a
// periodic integrand) in theta. The field comes from layer_field on its own
// finer radial tables, one per brute-force depth.
constexpr double kPi = 3.14159265358979323846;

struct LayerCase {
  Layer layer{6.0, 0.3, BaseCondition::bonded, 1.0, 1.0};
  double w = 1.0, c = 3.0;
  double szz(double r, double z) const { return layer_szz(layer, r, layer.thickness - z); }
  double norm() const {
    const double m = std::erf(c) - 2 * c / std::sqrt(kPi) * std::exp(-c * c);
    return 1.0 / (std::pow(kPi, 1.5) * w * w * w * m);
  }
};

// The brute-force average at the points (x, y) of the plane z; the field's
// radial tables (one per depth node, spacing 0.04, not the production 0.05)
// are shared by the points.
std::vector<double> brute_force_average(const LayerCase& L, const std::vector<std::pair<double, double>>& at_points,
                                        double z) {
  const double R = L.c * L.w, a = std::max(-R, -z), b = std::min(R, L.layer.thickness - z);
  const GaussRule& g = gauss_legendre(24);
  const int n_theta = 64;
  double reach = 0;
  for (auto [x, y] : at_points) reach = std::max(reach, std::hypot(x, y) + R + 0.2);
  std::vector<double> sums(at_points.size(), 0.0);
  for (std::size_t k = 0; k < g.nodes.size(); ++k) {
    const double t = 0.5 * (a + b) + 0.5 * (b - a) * g.nodes[k], wt = 0.5 * (b - a) * g.weights[k];
    const double rho_max = std::sqrt(R * R - t * t);
    const RadialTable field([&](double r) { return L.szz(r, z + t); }, reach, 0.04);
    for (std::size_t p = 0; p < at_points.size(); ++p) {
      const auto [x0, y0] = at_points[p];
      double disc = 0;
      for (std::size_t m = 0; m < g.nodes.size(); ++m) {
        const double rho = 0.5 * rho_max * (1 + g.nodes[m]), wr = 0.5 * rho_max * g.weights[m];
        double ring = 0;
        for (int q = 0; q < n_theta; ++q) {
          const double th = 2 * kPi * q / n_theta;
          ring += field(std::hypot(x0 + rho * std::cos(th), y0 + rho * std::sin(th)));
        }
        disc += wr * rho * std::exp(-rho * rho / (L.w * L.w)) * ring * 2 * kPi / n_theta;
      }
      sums[p] += wt * std::exp(-t * t / (L.w * L.w)) * disc;
    }
  }
  for (double& v : sums) v *= L.norm();
  return sums;
}

ScalarMap grid_points(double half_width, double h) {
  ScalarMap m;
  const int n = static_cast<int>(std::lround(2 * half_width / h)) + 1;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.x.push_back(-half_width + i * h);
      m.y.push_back(-half_width + j * h);
      m.value.push_back(0.0);
    }
  return m;
}

double value_at(const ScalarMap& m, double x, double y) {
  for (std::size_t k = 0; k < m.size(); ++k)
    if (std::abs(m.x[k] - x) < 1e-9 && std::abs(m.y[k] - y) < 1e-9) return m.value[k];
  ADD_FAILURE() << "no grid point at " << x << ", " << y;
  return 0;
}

// Trapezoid integral over a square grid map of spacing h.
double grid_integral(const ScalarMap& m, double half_width, double h) {
  double s = 0;
  for (std::size_t k = 0; k < m.size(); ++k) {
    const double ex = std::abs(std::abs(m.x[k]) - half_width) < 1e-9 ? 0.5 : 1.0;
    const double ey = std::abs(std::abs(m.y[k]) - half_width) < 1e-9 ? 0.5 : 1.0;
    s += m.value[k] * ex * ey * h * h;
  }
  return s;
}

TEST(KernelAverageLayer, MatchesBruteForceQuadratureOnTheBaseAndInside) {
  const LayerCase L;
  const double half = 8.0, h = 0.25;  // the discs of the points checked stay inside
  const ScalarMap pts = grid_points(half, h);
  const auto field = [&](double r, double z) { return L.szz(r, z); };
  for (double z : {0.0, 2.0}) {  // base (half the sphere below it); inside, 1 d clear of the load
    SCOPED_TRACE(z);
    const auto t0 = std::chrono::steady_clock::now();
    const auto avg = kernel_average_axisymmetric(pts, z, field, L.w, L.c, 0.0, L.layer.thickness);
    ASSERT_TRUE(avg.has_value());
    const double peak = value_at(*avg, 0, 0);
    const std::vector<std::pair<double, double>> at_points{{0.0, 0.0}, {1.5, 0.0}, {2.25, -1.0}};
    const std::vector<double> expect = brute_force_average(L, at_points, z);
    for (std::size_t p = 0; p < at_points.size(); ++p)
      EXPECT_NEAR(value_at(*avg, at_points[p].first, at_points[p].second), expect[p], 1e-4 * peak)
          << at_points[p].first << ", " << at_points[p].second;
    // Not the point field: averaging changes the value by more than 2 per cent.
    EXPECT_GT(std::abs(peak / L.szz(0, z) - 1), 0.02);
    std::printf("z %g: average at the axis %.6g, point %.6g (%.2f s)\n", z, peak, L.szz(0, z),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
}

// Integrated over an (effectively infinite) plane, the kernel average is
// sum_k w_k K(t_k) P(z + t_k), with K(t) = (e^{-t^2/w^2} - e^{-c^2})/(sqrt(pi) w m(c))
// the kernel's integral over its disc at offset t, and P the point field's
// plane integral; by force balance P = F at every depth, so the integral is
// also F int K(t) dt over the material (closed form with erf).
TEST(KernelAverageLayer, PlaneIntegralIsTheKernelWeightedIntegralOfThePointField) {
  const LayerCase L;
  const double half = 16.0, h = 0.5, H = L.layer.thickness, w = L.w, c = L.c;
  const ScalarMap pts = grid_points(half, h);
  const auto field = [&](double r, double z) { return L.szz(r, z); };
  const double m = std::erf(c) - 2 * c / std::sqrt(kPi) * std::exp(-c * c);
  auto K = [&](double t) { return (std::exp(-t * t / (w * w)) - std::exp(-c * c)) / (std::sqrt(kPi) * w * m); };
  for (double z : {0.0}) {  // the base plane (one plane: every layer evaluation costs ~0.4 ms)
    SCOPED_TRACE(z);
    const auto avg = kernel_average_axisymmetric(pts, z, field, w, c, 0.0, H);
    ASSERT_TRUE(avg.has_value());
    const double integral = grid_integral(*avg, half, h);
    const DepthNodes d = kernel_depth_nodes(z, w, c, 0.0, H);
    double weighted = 0;
    for (std::size_t k = 0; k < d.z.size(); ++k) {
      ScalarMap p = pts;
      const RadialTable point([&](double r) { return L.szz(r, d.z[k]); }, half * std::sqrt(2.0) + 0.2, 0.04);
      for (std::size_t i = 0; i < p.size(); ++i) p.value[i] = point(std::hypot(p.x[i], p.y[i]));
      weighted += d.weight[k] * K(d.z[k] - z) * grid_integral(p, half, h);
    }
    // The two differ only by the discs cut at the grid's edge, where the
    // layer's tail is not yet zero (measured 3e-4 at half-width 16).
    EXPECT_NEAR(integral, weighted, 6e-4 * weighted);
    // Force balance: the closed form, F int K over t in [max(-cw, -z), min(cw, H - z)].
    const double a = std::max(-c * w, -z), b = std::min(c * w, H - z);
    const double closed = L.layer.force * (0.5 * (std::erf(b / w) - std::erf(a / w)) -
                                           (b - a) * std::exp(-c * c) / (std::sqrt(kPi) * w)) / m;
    // The grid holds only part of the layer's slow tail: measured 1.4 %
    // short at half-width 16 and 0.9 % at 20, so short, and within 2 %. That
    // is the field's real tail, not quadrature loss at large r:
    // Layer.ForceOutsideARadiusIsTheRealTail finds 1.6 % and 1.0 % of F
    // outside these squares on the base by a Hankel form that never
    // evaluates the field at large r.
    EXPECT_LT(integral, closed);
    EXPECT_GT(integral, 0.98 * closed);
  }
}

}  // namespace
}  // namespace cvd::compare
