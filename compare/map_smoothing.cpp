#include "compare/map_smoothing.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "compare/kernel_convolution.hpp"
#include "compare/quadrature.hpp"
#include "dem/cg/gaussian_kernel.hpp"
#include "compare/radial_table.hpp"

namespace cvd::compare {
namespace {
std::vector<double> unique_sorted(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  std::vector<double> out;
  for (double x : v)
    if (out.empty() || x - out.back() > 1e-9) out.push_back(x);
  return out;
}

long index_of(const std::vector<double>& axis, double v) {
  const auto it = std::lower_bound(axis.begin(), axis.end(), v - 1e-9);
  if (it == axis.end() || std::abs(*it - v) > 1e-9) return -1;
  return it - axis.begin();
}
}  // namespace

DepthNodes kernel_depth_nodes(double z, double w, double c, double z_lo, double z_hi, int n) {
  const double a = std::max(z_lo, z - c * w), b = std::min(z_hi, z + c * w);
  DepthNodes d;
  if (!(b > a)) return d;  // the sphere misses the material
  const GaussRule& g = gauss_legendre(n);
  for (std::size_t k = 0; k < g.nodes.size(); ++k) {
    d.z.push_back(0.5 * (a + b) + 0.5 * (b - a) * g.nodes[k]);
    d.weight.push_back(0.5 * (b - a) * g.weights[k]);
  }
  return d;
}

DepthNodes wall_normal_nodes(double w, double c, double box_width, int n) {
  return kernel_depth_nodes(0.0, w, c, 0.0, box_width, n);
}

// By FFT (compare/kernel_convolution.hpp): the sum over the sphere's taps
// of every depth node's plane.
std::vector<double> kernel_average(const UniformGrid& g, const DepthNodes& nodes,
                                   const std::vector<std::vector<double>>& planes, double z, double w,
                                   double c) {
  const std::size_t n = static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny);
  if (planes.size() != nodes.z.size()) throw std::invalid_argument("kernel_average: one plane per depth node");
  for (const auto& p : planes)
    if (p.size() != n) throw std::invalid_argument("kernel_average: a plane does not fill the grid");
  KernelConvolution sum({g.hx, g.hy, g.nx, g.ny}, w, c, 1);
  for (std::size_t k = 0; k < planes.size(); ++k) sum.add_plane(nodes.z[k] - z, nodes.weight[k], planes[k].data(), 1);
  return sum.result(0);
}

std::optional<ScalarMap> kernel_average_axisymmetric(const ScalarMap& m, double z,
                                                     const std::function<double(double, double)>& field,
                                                     double w, double c, double z_lo, double z_hi,
                                                     double table_step) {
  const std::vector<double> xs = unique_sorted(m.x), ys = unique_sorted(m.y);
  const std::size_t nx = xs.size(), ny = ys.size();
  if (nx * ny != m.size() || nx < 2 || ny < 2) return std::nullopt;
  UniformGrid g;
  g.x0 = xs.front(), g.y0 = ys.front(), g.nx = static_cast<int>(nx), g.ny = static_cast<int>(ny);
  g.hx = (xs.back() - xs.front()) / static_cast<double>(nx - 1);
  g.hy = (ys.back() - ys.front()) / static_cast<double>(ny - 1);
  for (std::size_t i = 0; i < nx; ++i)
    if (std::abs(xs[i] - (g.x0 + static_cast<double>(i) * g.hx)) > 1e-6 * g.hx) return std::nullopt;
  for (std::size_t j = 0; j < ny; ++j)
    if (std::abs(ys[j] - (g.y0 + static_cast<double>(j) * g.hy)) > 1e-6 * g.hy) return std::nullopt;
  double reach = 0;
  for (double x : {xs.front(), xs.back()})
    for (double y : {ys.front(), ys.back()}) reach = std::max(reach, std::hypot(x, y));
  const DepthNodes nodes = kernel_depth_nodes(z, w, c, z_lo, z_hi);
  std::vector<std::vector<double>> planes;
  // Every depth's table has the same nodes, so each grid point is located
  // among them once (the first table's stencils serve them all).
  std::vector<RadialTable::Stencil> stencils;
  for (double zk : nodes.z) {
    const RadialTable table([&](double r) { return field(r, zk); }, reach + 2 * table_step, table_step);
    if (stencils.empty()) {
      stencils.resize(nx * ny);
      for (std::size_t j = 0; j < ny; ++j)
        for (std::size_t i = 0; i < nx; ++i) stencils[i + nx * j] = table.stencil(std::hypot(xs[i], ys[j]));
    }
    std::vector<double> p(nx * ny);
    for (std::size_t k = 0; k < p.size(); ++k) p[k] = table(stencils[k]);
    planes.push_back(std::move(p));
  }
  const std::vector<double> avg = kernel_average(g, nodes, planes, z, w, c);
  ScalarMap out = m;
  for (std::size_t k = 0; k < m.size(); ++k) {
    const long i = index_of(xs, m.x[k]), j = index_of(ys, m.y[k]);
    out.value[k] = avg[static_cast<std::size_t>(i + static_cast<long>(nx) * j)];
  }
  return out;
}

std::optional<ScalarMap> smooth_in_plane(const ScalarMap& m, double w) {
  const std::vector<double> xs = unique_sorted(m.x), ys = unique_sorted(m.y);
  const std::size_t nx = xs.size(), ny = ys.size();
  if (nx * ny != m.size() || nx < 2 || ny < 2) return std::nullopt;
  std::vector<double> grid(nx * ny, 0.0);
  std::vector<long> where(m.size());
  for (std::size_t k = 0; k < m.size(); ++k) {
    const long i = index_of(xs, m.x[k]), j = index_of(ys, m.y[k]);
    if (i < 0 || j < 0) return std::nullopt;
    where[k] = i + static_cast<long>(nx) * j;
    grid[static_cast<std::size_t>(where[k])] = m.value[k];
  }
  // 1-D factor exp(-x^2/w^2)/(sqrt(pi) w), times the node spacing (trapezoid weights).
  const double norm = cg::gaussian::norm_1d(w);
  auto pass = [&](const std::vector<double>& axis, std::vector<double>& data, bool along_x) {
    std::vector<double> out(data.size(), 0.0);
    const std::size_t n = axis.size();
    std::vector<double> weight(n);
    for (std::size_t a = 0; a < n; ++a)
      weight[a] = 0.5 * ((a + 1 < n ? axis[a + 1] - axis[a] : 0) + (a > 0 ? axis[a] - axis[a - 1] : 0));
    const std::size_t lines = along_x ? ny : nx;
    for (std::size_t line = 0; line < lines; ++line)
      for (std::size_t a = 0; a < n; ++a) {
        double s = 0;
        const auto b0 = static_cast<std::size_t>(std::lower_bound(axis.begin(), axis.end(), axis[a] - 3 * w) - axis.begin());
        const auto b1 = static_cast<std::size_t>(std::upper_bound(axis.begin(), axis.end(), axis[a] + 3 * w) - axis.begin());
        for (std::size_t b = b0; b < b1; ++b) {
          const double d = axis[b] - axis[a];
          const std::size_t idx = along_x ? b + nx * line : line + nx * b;
          s += weight[b] * std::exp(-d * d / (w * w)) * norm * data[idx];
        }
        out[along_x ? a + nx * line : line + nx * a] = s;
      }
    data.swap(out);
  };
  pass(xs, grid, true);
  pass(ys, grid, false);
  ScalarMap s = m;
  for (std::size_t k = 0; k < m.size(); ++k) s.value[k] = grid[static_cast<std::size_t>(where[k])];
  return s;
}

}  // namespace cvd::compare
