#include "dem/cg/kernel.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "dem/cg/gaussian_kernel.hpp"

namespace cvd::cg {
namespace {

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

}  // namespace

Kernel make_kernel(double omega, double cutoff) {
  if (!(omega > 0) || !(cutoff > 0)) throw std::invalid_argument("kernel: omega and cutoff must be positive");
  Kernel k;
  k.omega = omega;
  k.cutoff = cutoff;
  k.radius = cutoff * omega;
  k.radius2 = k.radius * k.radius;
  k.inv_w = 1.0 / omega;
  k.inv_w2 = 1.0 / (omega * omega);
  k.mass_inside = gaussian::mass_inside_sphere(cutoff);
  k.point_norm = gaussian::norm_3d(omega, cutoff);
  k.line_norm = gaussian::line_norm(omega, cutoff);
  return k;
}

double point_weight(const Kernel& k, const Vec3& R) {
  return gaussian::truncated_weight(dot(R, R), k.radius2, k.inv_w2, k.point_norm);
}

double line_weight(const Kernel& k, const Vec3& p, const Vec3& b) {
  return line_weight(k, p, make_branch(b));
}

}  // namespace cvd::cg
