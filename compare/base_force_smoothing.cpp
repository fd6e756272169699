#include "compare/base_force_smoothing.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "compare/quadrature.hpp"
#include "compare/radial_table.hpp"
#include "dem/cg/gaussian_kernel.hpp"

namespace cvd::compare {
namespace {

constexpr double pi = 3.14159265358979323846;

// The points binned in square cells of the kernel's radius, so that a source
// visits only the 3 x 3 cells about it.
class PointCells {
 public:
  PointCells(const ScalarMap& points, double cell) : cell_(cell) {
    x0_ = *std::min_element(points.x.begin(), points.x.end());
    y0_ = *std::min_element(points.y.begin(), points.y.end());
    const double x1 = *std::max_element(points.x.begin(), points.x.end());
    const double y1 = *std::max_element(points.y.begin(), points.y.end());
    nx_ = static_cast<long>((x1 - x0_) / cell) + 1;
    ny_ = static_cast<long>((y1 - y0_) / cell) + 1;
    start_.assign(static_cast<std::size_t>(nx_ * ny_ + 1), 0);
    std::vector<long> of(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      of[i] = index(points.x[i], points.y[i]);
      ++start_[static_cast<std::size_t>(of[i]) + 1];
    }
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    members_.resize(points.size());
    std::vector<std::size_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < points.size(); ++i) members_[fill[static_cast<std::size_t>(of[i])]++] = i;
  }

  // Calls visit(i) for every point within the cells that overlap the square
  // of half-side `reach` about (x, y).
  template <class Visit>
  void near(double x, double y, double reach, Visit&& visit) const {
    const long i0 = std::max(0L, cell_of(x - reach, x0_)), i1 = std::min(nx_ - 1, cell_of(x + reach, x0_));
    const long j0 = std::max(0L, cell_of(y - reach, y0_)), j1 = std::min(ny_ - 1, cell_of(y + reach, y0_));
    for (long j = j0; j <= j1; ++j)
      for (long i = i0; i <= i1; ++i) {
        const std::size_t c = static_cast<std::size_t>(i + nx_ * j);
        for (std::size_t m = start_[c]; m < start_[c + 1]; ++m) visit(members_[m]);
      }
  }

 private:
  long cell_of(double v, double v0) const { return static_cast<long>(std::floor((v - v0) / cell_)); }
  long index(double x, double y) const {
    return std::clamp(cell_of(x, x0_), 0L, nx_ - 1) + nx_ * std::clamp(cell_of(y, y0_), 0L, ny_ - 1);
  }
  double cell_, x0_ = 0, y0_ = 0;
  long nx_ = 1, ny_ = 1;
  std::vector<std::size_t> start_, members_;
};

// Reflection of v into [lo, hi] across the nearer edge (once, as the DEM's images).
double reflect(double v, double lo, double hi) { return v < lo ? 2 * lo - v : (v > hi ? 2 * hi - v : v); }

}  // namespace

double plane_kernel_weight(const PlaneKernel& k, double r2) {
  const double w2 = k.omega * k.omega, radius = k.cutoff * k.omega;
  if (!(r2 < radius * radius)) return 0.0;
  return cg::gaussian::norm_2d(k.omega, k.cutoff) * std::exp(-r2 / w2);
}

namespace {

// Every weight of the point-force sum: visit(n, i, K) for source n and map
// point i, in the order smooth_point_forces adds them.
template <class Visit>
void for_each_point_weight(const ScalarMap& points, const std::vector<double>& source_x,
                           const std::vector<double>& source_y, const PlaneKernel& k, Visit&& visit) {
  if (points.size() == 0) return;
  const double radius = k.cutoff * k.omega;
  const PointCells cells(points, radius);
  for (std::size_t n = 0; n < source_x.size(); ++n) {
    // As dem/cg/wall_force.cpp: the source clamped onto the map, then its
    // images across each edge that lies within reach (2 c w) of it.
    const double x = std::clamp(source_x[n], k.x_lo, k.x_hi), y = std::clamp(source_y[n], k.y_lo, k.y_hi);
    for (double xi : {x, 2 * k.x_lo - x, 2 * k.x_hi - x}) {
      if (xi != x && std::abs(xi - x) >= 2 * radius) continue;
      for (double yi : {y, 2 * k.y_lo - y, 2 * k.y_hi - y}) {
        if (yi != y && std::abs(yi - y) >= 2 * radius) continue;
        cells.near(xi, yi, radius, [&](std::size_t i) {
          const double dx = points.x[i] - xi, dy = points.y[i] - yi;
          const double w = plane_kernel_weight(k, dx * dx + dy * dy);
          if (w != 0.0) visit(n, i, w);
        });
      }
    }
  }
}

}  // namespace

ScalarMap smooth_point_forces(const ScalarMap& points, const PointForces& sources, const PlaneKernel& k) {
  ScalarMap out{points.x, points.y, std::vector<double>(points.size(), 0.0)};
  for_each_point_weight(points, sources.x, sources.y, k,
                        [&](std::size_t n, std::size_t i, double w) { out.value[i] += sources.f[n] * w; });
  return out;
}

PointForceSmoothing::PointForceSmoothing(const ScalarMap& points, const std::vector<double>& source_x,
                                         const std::vector<double>& source_y, const PlaneKernel& k)
    : points_(points.size()), sources_(source_x.size()), start_(source_x.size() + 1, 0) {
  if (source_y.size() != source_x.size()) throw std::invalid_argument("PointForceSmoothing: x and y differ in size");
  for_each_point_weight(points, source_x, source_y, k, [&](std::size_t n, std::size_t i, double w) {
    ++start_[n + 1];
    point_.push_back(static_cast<std::uint32_t>(i));
    weight_.push_back(w);
  });
  for (std::size_t n = 1; n < start_.size(); ++n) start_[n] += start_[n - 1];
}

std::vector<double> PointForceSmoothing::apply(const std::vector<double>& forces) const {
  if (forces.size() != sources_) throw std::invalid_argument("PointForceSmoothing: forces of other sources");
  std::vector<double> out(points_, 0.0);
  for (std::size_t n = 0; n < sources_; ++n)
    for (std::size_t m = start_[n]; m < start_[n + 1]; ++m) out[point_[m]] += forces[n] * weight_[m];
  return out;
}

namespace {

// The polar quadrature of the base-force kernel's disc: Gauss-Legendre in
// the radius, the trapezoid rule in the angle,
//   integral_0^{cw} rho phi_2(rho) integral_0^{2pi} sigma(p + rho e_theta) dtheta drho.
struct DiscRule {
  std::vector<double> rho, weight, cs, sn;

  DiscRule(const PlaneKernel& k, int radial_nodes, int angles) {
    const double radius = k.cutoff * k.omega;
    const GaussRule& g = gauss_legendre(radial_nodes);
    rho.resize(g.nodes.size()), weight.resize(g.nodes.size());
    for (std::size_t a = 0; a < g.nodes.size(); ++a) {
      rho[a] = 0.5 * radius * (g.nodes[a] + 1);
      weight[a] = 0.5 * radius * g.weights[a] * rho[a] * plane_kernel_weight(k, rho[a] * rho[a]) * 2 * pi / angles;
    }
    cs.resize(static_cast<std::size_t>(angles)), sn.resize(cs.size());
    for (int t = 0; t < angles; ++t) {
      // Offset by half a step: no node sits on a grid line through p.
      const double theta = 2 * pi * (t + 0.5) / angles;
      cs[static_cast<std::size_t>(t)] = std::cos(theta), sn[static_cast<std::size_t>(t)] = std::sin(theta);
    }
  }

  // The average at (x, y) of f(node x, node y).
  template <class F>
  double average(double x, double y, const F& f) const {
    double sum = 0;
    for (std::size_t a = 0; a < rho.size(); ++a) {
      double ring = 0;
      for (std::size_t t = 0; t < cs.size(); ++t) ring += f(x + rho[a] * cs[t], y + rho[a] * sn[t]);
      sum += weight[a] * ring;
    }
    return sum;
  }
};

void check_reach(const PlaneKernel& k) {
  if (k.cutoff * k.omega > std::min(k.x_hi - k.x_lo, k.y_hi - k.y_lo))
    throw std::invalid_argument("smooth_base_field: the kernel (c w) reaches past the opposite wall");
}

}  // namespace

ScalarMap smooth_base_field(const ScalarMap& points, const std::function<double(double, double)>& sigma,
                            const PlaneKernel& k, int radial_nodes, int angles) {
  check_reach(k);
  const DiscRule rule(k, radial_nodes, angles);
  auto reflected = [&](double x, double y) { return sigma(reflect(x, k.x_lo, k.x_hi), reflect(y, k.y_lo, k.y_hi)); };
  ScalarMap out{points.x, points.y, std::vector<double>(points.size(), 0.0)};
  for (std::size_t i = 0; i < points.size(); ++i) out.value[i] = rule.average(points.x[i], points.y[i], reflected);
  return out;
}

namespace {
// smooth_radial_base_field for any callable sigma(r): a radial table is
// called directly (inlined), not through std::function, at the ~10^8 disc
// nodes of the points near the walls of a large box.
template <class Sigma>
ScalarMap smooth_radial(const ScalarMap& points, const Sigma& sigma, const PlaneKernel& k, int radial_nodes,
                        int angles, double table_step) {
  check_reach(k);
  const DiscRule rule(k, radial_nodes, angles);
  const double radius = k.cutoff * k.omega;
  // Inside: the whole disc within the box, so no node is reflected.
  auto inside = [&](std::size_t i) {
    return points.x[i] - radius >= k.x_lo && points.x[i] + radius <= k.x_hi && points.y[i] - radius >= k.y_lo &&
           points.y[i] + radius <= k.y_hi;
  };
  double reach = -1;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (inside(i)) reach = std::max(reach, std::hypot(points.x[i], points.y[i]));
  std::optional<RadialTable> table;
  if (reach >= 0) {
    auto plain = [&](double x, double y) { return sigma(std::sqrt(x * x + y * y)); };
    table.emplace([&](double r) { return rule.average(r, 0.0, plain); }, reach, table_step);
  }
  auto reflected = [&](double x, double y) {
    x = reflect(x, k.x_lo, k.x_hi), y = reflect(y, k.y_lo, k.y_hi);
    return sigma(std::sqrt(x * x + y * y));
  };
  ScalarMap out{points.x, points.y, std::vector<double>(points.size(), 0.0)};
  // Each point on its own: shared among threads, the same values for any count.
  const auto n = static_cast<std::ptrdiff_t>(points.size());
#pragma omp parallel for schedule(dynamic, 256)
  for (std::ptrdiff_t p = 0; p < n; ++p) {
    const auto i = static_cast<std::size_t>(p);
    out.value[i] = inside(i) ? (*table)(std::hypot(points.x[i], points.y[i]))
                             : rule.average(points.x[i], points.y[i], reflected);
  }
  return out;
}
}  // namespace

ScalarMap smooth_radial_base_field(const ScalarMap& points, const std::function<double(double)>& sigma,
                                   const PlaneKernel& k, int radial_nodes, int angles, double table_step) {
  return smooth_radial(points, sigma, k, radial_nodes, angles, table_step);
}

ScalarMap smooth_radial_base_field(const ScalarMap& points, const RadialTable& sigma, const PlaneKernel& k,
                                   int radial_nodes, int angles, double table_step) {
  return smooth_radial(points, sigma, k, radial_nodes, angles, table_step);
}

}  // namespace cvd::compare
