#include "dem/cg/kernel.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cvd::cg {
namespace {

constexpr double pi = 3.14159265358979323846;
constexpr double two_over_sqrt_pi = 1.12837916709551257390;

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// erf(ub) - erf(ua) for ua < ub, without cancelling two numbers near +-1.
double erf_difference(double ua, double ub) {
  if (ua >= 0) return std::erfc(ua) - std::erfc(ub);
  if (ub <= 0) return std::erfc(-ub) - std::erfc(-ua);
  return std::erf(ub) - std::erf(ua);
}

// Below this |b|(s_b - s_a)/w the erf difference is taken from its series.
constexpr double short_interval = 1e-3;

}  // namespace

double kernel_mass_inside(double omega, double radius) {
  const double a = radius / omega;
  return std::erf(a) - two_over_sqrt_pi * a * std::exp(-a * a);
}

Kernel make_kernel(double omega, double cutoff) {
  if (!(omega > 0) || !(cutoff > 0)) throw std::invalid_argument("kernel: omega and cutoff must be positive");
  Kernel k;
  k.omega = omega;
  k.cutoff = cutoff;
  k.radius = cutoff * omega;
  k.radius2 = k.radius * k.radius;
  k.inv_w2 = 1.0 / (omega * omega);
  k.mass_inside = kernel_mass_inside(omega, k.radius);
  k.point_norm = 1.0 / (std::pow(pi, 1.5) * omega * omega * omega * k.mass_inside);
  k.line_norm = 1.0 / (2.0 * pi * omega * omega * k.mass_inside);
  return k;
}

double point_weight(const Kernel& k, const Vec3& R) {
  const double r2 = dot(R, R);
  return r2 < k.radius2 ? k.point_norm * std::exp(-r2 * k.inv_w2) : 0.0;
}

double line_weight(const Kernel& k, const Vec3& p, const Vec3& b) {
  const double A = dot(b, b), B = dot(p, b), C = dot(p, p);
  const double c2 = k.radius2;
  // Part of s in [0,1] with A s^2 + 2 B s + C < c^2. The ball is convex, so
  // both ends inside means the whole segment is inside.
  double sa = 0, sb = 1;
  const double f1 = C + 2 * B + A;
  if (!(C < c2 && f1 < c2)) {
    const double disc = B * B - A * (C - c2);
    if (A <= 0 || disc <= 0) return 0.0;
    const double q = -(B + std::copysign(std::sqrt(disc), B));
    if (q == 0) return 0.0;
    const double r1 = q / A, r2 = (C - c2) / q;
    sa = std::max(0.0, std::min(r1, r2));
    sb = std::min(1.0, std::max(r1, r2));
    if (!(sb > sa)) return 0.0;
  }
  const double w = k.omega;
  const double L = std::sqrt(A);
  const double delta = L * (sb - sa) / w;  // u_b - u_a
  if (delta < short_interval) {
    // erf(m + d/2) - erf(m - d/2) = (2/sqrt pi) e^{-m^2} d
    //   [1 + (4m^2 - 2) d^2/24 + (16m^4 - 48m^2 + 12) d^4/1920 + O(d^6)]
    const double sm = 0.5 * (sa + sb);
    const Vec3 R{p[0] + sm * b[0], p[1] + sm * b[1], p[2] + sm * b[2]};
    const double m = L > 0 ? (A * sm + B) / (L * w) : 0.0;
    const double m2 = m * m, d2 = delta * delta;
    const double series =
        1.0 + (4 * m2 - 2) * d2 / 24.0 + (16 * m2 * m2 - 48 * m2 + 12) * d2 * d2 / 1920.0;
    return (sb - sa) * k.point_norm * std::exp(-dot(R, R) * k.inv_w2) * series;
  }
  const double ua = (A * sa + B) / (L * w), ub = (A * sb + B) / (L * w);
  // Foot of the perpendicular from the point to the line, s0 = -B/A; h^2 from
  // the vector (not C - B^2/A, which cancels when p is nearly along b).
  const double s0 = -B / A;
  const Vec3 H{p[0] + s0 * b[0], p[1] + s0 * b[1], p[2] + s0 * b[2]};
  return k.line_norm * std::exp(-dot(H, H) * k.inv_w2) * erf_difference(ua, ub) / L;
}

}  // namespace cvd::cg
