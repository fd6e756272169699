#include "compare/boussinesq.hpp"

#include <cmath>

namespace cvd::compare {
namespace {
constexpr double pi = 3.14159265358979323846;
}

double boussinesq_szz(double force, double r, double zeta) {
  const double rho2 = r * r + zeta * zeta;
  const double rho = std::sqrt(rho2);
  return 3.0 * force * zeta * zeta * zeta / (2.0 * pi * rho2 * rho2 * rho);
}

// Polar components first (tension positive, Johnson eq. 3.18a), then rotated
// to x, y and negated. With q = 1 - 2nu:
//   sigma_r     = (F/2pi)[ q/r^2 (1 - zeta/rho) - 3 zeta r^2/rho^5 ]
//   sigma_theta = -(F/2pi) q [ 1/r^2 (1 - zeta/rho) - zeta/rho^3 ]
//   sigma_zeta  = -3 F zeta^3/(2 pi rho^5),  tau_{r zeta} = -3 F r zeta^2/(2 pi rho^5)
// The factor (1 - zeta/rho)/r^2 = 1/(rho (rho + zeta)) is used in that form:
// it is finite on the axis and free of cancellation near it.
Stress boussinesq_stress(const HalfSpace& h, double x, double y, double zeta) {
  const double F = h.force, q = 1.0 - 2.0 * h.nu;
  const double r2 = x * x + y * y;
  const double rho2 = r2 + zeta * zeta;
  const double rho = std::sqrt(rho2);
  const double rho3 = rho2 * rho, rho5 = rho3 * rho2;
  const double g = 1.0 / (rho * (rho + zeta));  // (1 - zeta/rho)/r^2
  const double c = F / (2.0 * pi);

  // Tension-positive Cartesian components: sigma_ab = sigma_theta delta_ab +
  // (sigma_r - sigma_theta) n_a n_b with n = (x, y)/r; written without 1/r^2.
  const double s_theta = -c * q * (g - zeta / rho3);
  // (sigma_r - sigma_theta)/r^2, using (2g - zeta/rho^3)/r^2 = (2 rho + zeta)/(rho^3 (rho + zeta)^2).
  const double diff_over_r2 =
      c * (q * (2.0 * rho + zeta) / (rho3 * (rho + zeta) * (rho + zeta)) - 3.0 * zeta / rho5);
  Stress s;
  s.xx = -(s_theta + diff_over_r2 * x * x);
  s.yy = -(s_theta + diff_over_r2 * y * y);
  s.xy = -(diff_over_r2 * x * y);
  s.zz = 3.0 * F * zeta * zeta * zeta / (2.0 * pi * rho5);
  // Compression-positive shear on planes of constant depth, in the z-up frame:
  // the stress is a radial compression along (x, y, -zeta)/rho, hence the sign.
  const double t = -3.0 * F * zeta * zeta / (2.0 * pi * rho5);
  s.xz = t * x;
  s.yz = t * y;
  return s;
}

Displacement boussinesq_displacement(const HalfSpace& h, double x, double y, double zeta) {
  const double rho2 = x * x + y * y + zeta * zeta;
  const double rho = std::sqrt(rho2);
  const double rho3 = rho2 * rho;
  const double c = h.force / (4.0 * pi * h.shear_modulus);
  const double q = 1.0 - 2.0 * h.nu;
  const double u_zeta = c * (zeta * zeta / rho3 + 2.0 * (1.0 - h.nu) / rho);
  const double radial_over_r = c * (zeta / rho3 - q / (rho * (rho + zeta)));  // u_r / r
  return {radial_over_r * x, radial_over_r * y, -u_zeta};
}

double boussinesq_fwhm(double depth) {
  return 2.0 * depth * std::sqrt(std::pow(2.0, 0.4) - 1.0);
}

}  // namespace cvd::compare
