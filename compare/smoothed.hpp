#pragma once
// The Boussinesq field coarse-grained with the DEM kernel (docs/model.md §6-§7),
// so that a coarse-grained DEM field is compared like with like:
//   sigma_bar(x) = integral phi(x - y) sigma(y) dy,
//   phi(R) = exp(-|R|^2/w^2) / (pi^(3/2) w^3)   (dem/cg/gaussian_kernel.hpp, untruncated here),
// with the field taken as zero above the loaded surface (zeta < 0).
//
// Method: the half-space field is a Hankel integral over xi whose depth
// dependence is (alpha + beta xi zeta) e^{-xi zeta}. The in-plane Gaussian
// becomes the factor exp(-xi^2 w^2/4); the depth Gaussian, integrated over
// zeta' > 0 in closed form (erfc, written with erfcx to avoid overflow),
// leaves one smooth, Gaussian-damped Hankel integral per point.
#include <cmath>

namespace cvd::compare {

// erfcx(x) = exp(x^2) erfc(x), accurate for all x >= 0 (continued fraction
// for x >= 5, where erfc underflows relative to exp(x^2)).
double erfcx(double x);

// integral_0^inf g(zeta - t) (alpha + beta xi t) e^{-xi t} dt,
// g(u) = exp(-u^2/w^2)/(sqrt(pi) w): the 1-D Gaussian of the kernel.
double depth_smoothed_transform(double alpha, double beta, double xi, double zeta, double w);

// The same over the slab 0 < zeta' < H only (the field also zero below the
// depth H, where the DEM packing ends at its base):
//   D(alpha, beta, xi, zeta) - e^{-xi H} D(alpha + beta xi H, beta, xi, zeta - H),
// from t = H + t' in the tail integral over t > H.
double slab_smoothed_transform(double alpha, double beta, double xi, double zeta, double w, double H);

struct SmoothedBoussinesq {
  double force = 1.0;
  double nu = 0.25;
  double omega = 1.0;  // kernel width w (standard deviation w/sqrt 2)
  // Depth below the load where the material ends (the base of the box);
  // infinite for the half-space. A DEM map coarse-grained on or near the base
  // sees no particles below it, and its like-with-like partner must not either.
  double slab_depth = HUGE_VAL;
};

// Coarse-grained sigma_zz at horizontal distance r and depth zeta (any sign)
// below the load point: (F/2pi) integral xi e^{-xi^2 w^2/4} S(1, 1) J0(xi r) dxi.
double smoothed_szz(const SmoothedBoussinesq& b, double r, double zeta);
// Coarse-grained sigma_xx + sigma_yy: the half-space coefficient of the
// in-plane trace is (F/2pi)(1 + 2 nu - xi zeta) e^{-xi zeta} (compression positive).
double smoothed_inplane_trace(const SmoothedBoussinesq& b, double r, double zeta);
// Coarse-grained sigma_rz (z-up frame): coefficient -(F/2pi) xi zeta e^{-xi zeta}, kernel J1.
double smoothed_srz(const SmoothedBoussinesq& b, double r, double zeta);

}  // namespace cvd::compare
