#include "dem/cg/kernel.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cvd::cg {
namespace {

constexpr double pi = 3.14159265358979323846;
constexpr double two_over_sqrt_pi = 1.12837916709551257390;

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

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
  k.inv_w = 1.0 / omega;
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
  return line_weight(k, p, make_branch(b));
}

}  // namespace cvd::cg
