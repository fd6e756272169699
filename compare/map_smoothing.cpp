#include "compare/map_smoothing.hpp"

#include <algorithm>
#include <cmath>

namespace cvd::compare {
namespace {
constexpr double pi = 3.14159265358979323846;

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
          s += weight[b] * std::exp(-d * d / (w * w)) / (std::sqrt(pi) * w) * data[idx];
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
