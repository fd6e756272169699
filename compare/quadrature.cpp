#include "compare/quadrature.hpp"

#include "compare/bessel.hpp"

#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>

namespace cvd::compare {
namespace {
constexpr double pi = 3.14159265358979323846;

GaussRule make_rule(int n) {
  GaussRule g;
  g.nodes.resize(n);
  g.weights.resize(n);
  for (int i = 0; i < n; ++i) {
    // Tricomi's initial guess, then Newton on P_n via the three-term recurrence.
    double x = std::cos(pi * (i + 0.75) / (n + 0.5));
    double dp = 1;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1, p1 = x;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      const double pn = n == 1 ? x : p1, pm = n == 1 ? 1.0 : p0;
      dp = n * (x * pn - pm) / (x * x - 1.0);
      const double dx = pn / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    g.nodes[i] = x;
    g.weights[i] = 2.0 / ((1.0 - x * x) * dp * dp);
  }
  return g;
}

double apply(const GaussRule& g, const std::function<double(double)>& f, double a, double b) {
  const double m = 0.5 * (a + b), h = 0.5 * (b - a);
  double s = 0;
  for (std::size_t i = 0; i < g.nodes.size(); ++i) s += g.weights[i] * f(m + h * g.nodes[i]);
  return s * h;
}

double adaptive(const std::function<double(double)>& f, double a, double b, double tol,
                double rel, int depth, const GaussRule& lo, const GaussRule& hi) {
  const double coarse = apply(lo, f, a, b), fine = apply(hi, f, a, b);
  if (std::abs(fine - coarse) <= std::max(tol, rel * std::abs(fine)) || depth <= 0) return fine;
  const double m = 0.5 * (a + b);
  return adaptive(f, a, m, 0.5 * tol, rel, depth - 1, lo, hi) +
         adaptive(f, m, b, 0.5 * tol, rel, depth - 1, lo, hi);
}
}  // namespace

const GaussRule& gauss_legendre(int n) {
  static std::mutex mutex;
  static std::map<int, GaussRule> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(n);
  if (it == cache.end()) it = cache.emplace(n, make_rule(n)).first;
  return it->second;
}

double integrate_adaptive(const std::function<double(double)>& f, double a, double b,
                          double abs_tol, double rel_tol, int max_depth) {
  return adaptive(f, a, b, abs_tol, rel_tol, max_depth, gauss_legendre(12), gauss_legendre(24));
}

double hankel_integral(const std::function<double(double)>& f, int order, double r,
                       const HankelOptions& o) {
  if (order != 0 && order != 1) throw std::invalid_argument("hankel_integral: order must be 0 or 1");
  if (!(o.xi_scale > 0)) throw std::invalid_argument("hankel_integral: xi_scale must be positive");
  const double xi_max = o.xi_max > 0 ? o.xi_max : 2000.0 * o.xi_scale;
  auto integrand = [&](double xi) { const double x = xi * r;
    return f(xi) * (order == 0 ? bessel_j0(x) : bessel_j1(x)); };
  // Panel ends: the asymptotic zeros (k + order/2 - 1/4) pi / r of J_order(xi r),
  // refined nowhere: exact zeros are not needed, only that no panel spans more
  // than about half a period. Panels also stay within the decay length.
  const double period_half = r > 0 ? pi / r : 1e300;
  const double width = std::min(period_half, o.xi_scale);
  double total = 0, a = 0;
  double b = r > 0 ? std::min((0.75 + 0.5 * order) * pi / r, width) : width;
  int quiet = 0;
  while (a < xi_max) {
    const double piece = adaptive(integrand, a, b, std::max(o.abs_tol, 1e-2 * o.rel_tol * std::abs(total)),
                                  1e-2 * o.rel_tol, 10, gauss_legendre(12), gauss_legendre(24));
    total += piece;
    // Stop after 6 consecutive panels that change nothing at rel_tol, and
    // only once the panels have passed 10 decay lengths (f may start small).
    quiet = std::abs(piece) <= o.rel_tol * std::abs(total) || std::abs(piece) <= o.abs_tol ? quiet + 1 : 0;
    if (quiet >= 6 && b > 10.0 * o.xi_scale) break;
    a = b;
    b = a + width;
  }
  return total;
}

}  // namespace cvd::compare
