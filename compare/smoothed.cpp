#include "compare/smoothed.hpp"

#include <cmath>

#include "compare/quadrature.hpp"

namespace cvd::compare {
namespace {
constexpr double pi = 3.14159265358979323846;
constexpr double sqrt_pi = 1.77245385090551602730;

HankelOptions options_for(double zeta, double w) {
  HankelOptions o;
  o.xi_scale = 1.0 / (std::max(zeta, 0.0) + 0.5 * w);
  o.rel_tol = 1e-12;
  // The field is of order 1/(|zeta| + w)^2; below 1e-15 of that nothing counts.
  const double scale = std::abs(zeta) + w;
  o.abs_tol = 1e-15 / (scale * scale);
  return o;
}

double smoothed_hankel(const SmoothedBoussinesq& b, double alpha, double beta, int order, double r,
                       double zeta) {
  const double w = b.omega;
  auto f = [&](double xi) {
    return xi * std::exp(-0.25 * xi * xi * w * w) * depth_smoothed_transform(alpha, beta, xi, zeta, w);
  };
  return b.force / (2 * pi) * hankel_integral(f, order, r, options_for(zeta, w));
}
}  // namespace

double erfcx(double x) {
  if (x < 5) return std::exp(x * x) * std::erfc(x);
  // erfc(x) = exp(-x^2)/sqrt(pi) * 1/(x + (1/2)/(x + 1/(x + (3/2)/(x + ...))))
  // (Abramowitz & Stegun 7.1.14), evaluated from the bottom.
  double t = x;
  for (int n = 60; n >= 1; --n) t = x + 0.5 * n / t;
  return 1.0 / (sqrt_pi * t);
}

// With m = zeta - xi w^2/2 and a = -m/w, completing the square gives
//   integral_0^inf g(zeta-t) e^{-xi t} dt   = X/2,
//   integral_0^inf g(zeta-t) t e^{-xi t} dt = m X/2 + (w / (2 sqrt pi)) e^{-zeta^2/w^2},
//   X = exp(a^2 - zeta^2/w^2) erfc(a),
// X taken as e^{-zeta^2/w^2} erfcx(a) for a >= 0; for a < 0 the exponent
// a^2 - zeta^2/w^2 = xi (xi w^2/4 - zeta) is negative, so the direct form is safe.
double depth_smoothed_transform(double alpha, double beta, double xi, double zeta, double w) {
  const double m = zeta - 0.5 * xi * w * w;
  const double a = -m / w;
  const double z2 = zeta * zeta / (w * w);
  const double X = a >= 0 ? std::exp(-z2) * erfcx(a) : std::exp(a * a - z2) * std::erfc(a);
  return 0.5 * X * (alpha + beta * xi * m) + beta * xi * w / (2 * sqrt_pi) * std::exp(-z2);
}

double smoothed_szz(const SmoothedBoussinesq& b, double r, double zeta) {
  return smoothed_hankel(b, 1.0, 1.0, 0, r, zeta);
}

double smoothed_inplane_trace(const SmoothedBoussinesq& b, double r, double zeta) {
  return smoothed_hankel(b, 1.0 + 2.0 * b.nu, -1.0, 0, r, zeta);
}

double smoothed_srz(const SmoothedBoussinesq& b, double r, double zeta) {
  if (r == 0) return 0;
  return -smoothed_hankel(b, 0.0, 1.0, 1, r, zeta);
}

}  // namespace cvd::compare
