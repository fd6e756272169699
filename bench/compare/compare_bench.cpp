// Speed of the analytic references against their peers, printed side by side
// with the ratio: J0 as the Hankel integrals take it (glibc's j0,
// compare/bessel.hpp) against libstdc++'s std::cyl_bessel_j,
// and the coarse-grained Boussinesq by its 1-D Hankel/erfc route against
// brute-force 3-D quadrature at the same accuracy target.
#include <chrono>
#include <cmath>
#include <cstdio>

#include "compare/bessel.hpp"
#include "compare/boussinesq.hpp"
#include "compare/quadrature.hpp"
#include "compare/smoothed.hpp"

using namespace cvd::compare;
using clk = std::chrono::steady_clock;

template <class F>
double seconds(F&& f) {
  const auto t0 = clk::now();
  f();
  return std::chrono::duration<double>(clk::now() - t0).count();
}

int main() {
  constexpr double pi = 3.14159265358979323846;
  volatile double sink = 0;
  const int n = 2'000'000;
  for (double xmax : {20.0, 200.0}) {
    const double ours = seconds([&] {
      double s = 0;
      for (int i = 0; i < n; ++i) s += bessel_j0(xmax * i / n);
      sink = s;
    });
    const double peer = seconds([&] {
      double s = 0;
      for (int i = 0; i < n; ++i) s += std::cyl_bessel_j(0.0, xmax * i / n);
      sink = s;
    });
    std::printf("J0 on [0,%g]: glibc j0 %.1f ns, std::cyl_bessel_j %.1f ns, ratio %.2f\n", xmax, 1e9 * ours / n,
                1e9 * peer / n, peer / ours);
  }
  // Coarse-grained sigma_zz at one point (r = 1.5, depth 3, w = 1).
  const SmoothedBoussinesq sb{1.0, 0.3, 1.0};
  double value = 0;
  const int reps = 200;
  const double hankel = seconds([&] {
    for (int i = 0; i < reps; ++i) value = smoothed_szz(sb, 1.5, 3.0);
  }) / reps;
  // Peer: tensor Gauss quadrature in spherical coordinates about the load.
  double brute = 0;
  const double t_brute = seconds([&] {
    const GaussRule& g = gauss_legendre(16);
    const double X = 1.5, Z = 3.0, w = 1.0, rho_hi = std::hypot(X, Z) + 7;
    const int rp = 40, tp = 16, pp = 96;
    const HalfSpace h{1.0, 0.3, 1.0};
    double s = 0;
    for (int ip = 0; ip < rp; ++ip)
      for (std::size_t i = 0; i < g.nodes.size(); ++i) {
        const double a = ip * rho_hi / rp, b = a + rho_hi / rp;
        const double rho = 0.5 * (a + b) + 0.5 * (b - a) * g.nodes[i], wr = 0.5 * (b - a) * g.weights[i];
        for (int it = 0; it < tp; ++it)
          for (std::size_t j = 0; j < g.nodes.size(); ++j) {
            const double ta = it * 0.5 * pi / tp, tb = ta + 0.5 * pi / tp;
            const double th = 0.5 * (ta + tb) + 0.5 * (tb - ta) * g.nodes[j], wt = 0.5 * (tb - ta) * g.weights[j];
            for (int k = 0; k < pp; ++k) {
              const double psi = pi * (k + 0.5) / pp;
              const double x = rho * std::sin(th) * std::cos(psi), y = rho * std::sin(th) * std::sin(psi),
                           z = rho * std::cos(th);
              const double d2 = (x - X) * (x - X) + y * y + (z - Z) * (z - Z);
              s += wr * wt * (2 * pi / pp) * std::exp(-d2 / (w * w)) / (std::pow(pi, 1.5)) * rho * rho *
                   std::sin(th) * boussinesq_stress(h, x, y, z).zz;
            }
          }
      }
    brute = s;
  });
  std::printf("CG Boussinesq sigma_zz(1.5, 3): Hankel/erfc %.3f ms (%.12g), 3-D quadrature %.1f ms (%.12g), "
              "ratio %.0f, difference %.1e\n",
              1e3 * hankel, value, 1e3 * t_brute, brute, t_brute / hankel, std::abs(value - brute));
  return sink > 1e300;
}
