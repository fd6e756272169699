#pragma once
// Boussinesq: a point force F pushing down on an elastic half-space
// (docs/model.md §7). Compression positive. The load point is the origin of the
// local frame; x, y are horizontal offsets and zeta >= 0 the depth below the
// load point. Tensor and vector components are returned in the toolkit frame
// (z up, so u_z = -u_zeta and sigma_xz = -sigma_{x zeta}).
#include <array>

namespace cvd::compare {

// Symmetric stress tensor, compression positive, toolkit frame.
struct Stress {
  double xx = 0, yy = 0, zz = 0, xy = 0, xz = 0, yz = 0;
};

struct Displacement {
  double x = 0, y = 0, z = 0;  // toolkit frame: z up
};

// Parameters of the half-space solution. Stresses depend on nu only (and
// sigma_zz, sigma_rz on neither); displacements scale with 1/G.
struct HalfSpace {
  double force = 1.0;  // F [mg], pushing down
  double nu = 0.25;    // Poisson ratio
  double shear_modulus = 1.0;  // G [mg/d^2]
};

// sigma_zz = 3 F zeta^3 / (2 pi rho^5)   (docs/model.md §7)
double boussinesq_szz(double force, double r, double zeta);

// All six components (docs/model.md §7; Johnson, Contact Mechanics, eq. 3.18a
// with compression positive). Defined for zeta > 0 or r > 0.
Stress boussinesq_stress(const HalfSpace& h, double x, double y, double zeta);

// u_zeta = (F/4 pi G)[zeta^2/rho^3 + 2(1-nu)/rho],
// u_x    = (F/4 pi G)[x zeta/rho^3 - (1-2nu) x/(rho(rho+zeta))]   (docs/model.md §7)
Displacement boussinesq_displacement(const HalfSpace& h, double x, double y, double zeta);

// Full width at half maximum of sigma_zz on the plane at depth H:
// sigma_zz(r)/sigma_zz(0) = (1 + r^2/H^2)^(-5/2) = 1/2  =>  2 H sqrt(2^(2/5) - 1).
double boussinesq_fwhm(double depth);

}  // namespace cvd::compare
