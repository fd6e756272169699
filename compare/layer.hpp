#pragma once
// Point force F on an elastic layer of thickness H over a rigid base
// (docs/model.md §7), by Hankel transform of Love's strain function. The
// infinite-L limit of the confined box, and a check on the FEM.
//
// Frame as compare/boussinesq.hpp: zeta is the depth below the load point,
// the base lies at zeta = H; results are compression positive, in the z-up
// toolkit frame (u_z = -u_zeta, sigma_rz = shear on planes of constant depth).
namespace cvd::compare {

enum class BaseCondition {
  smooth,  // u_z = 0 and no shear traction at the base
  bonded,  // u = 0 at the base
};

struct Layer {
  double thickness = 1.0;  // H [d]
  double nu = 0.25;
  BaseCondition base = BaseCondition::smooth;
  double force = 1.0;          // F [mg], pushing down
  double shear_modulus = 1.0;  // G [mg/d^2]; scales displacements only
};

// Transfer function of the base normal stress, s = xi H:
//   sigma_zz(r, H) = (F/2pi) integral_0^inf xi K(xi H) J0(xi r) dxi.
// Smooth base (docs/model.md §7): K(s) = 2 (sinh s + s cosh s) / (sinh 2s + 2s).
double base_transfer_smooth(double s);
// Bonded base, derived here (see layer.cpp for the derivation):
//   K(s) = 8 (1-nu) [2 (1-nu) cosh s + s sinh s] / [2 k cosh 2s + 1 + k^2 + 4 s^2],  k = 3 - 4 nu.
double base_transfer_bonded(double s, double nu);
double base_transfer(const Layer& layer, double s);

// sigma_zz on the base at radius r, from the closed-form transfer function.
double layer_base_szz(const Layer& layer, double r);

// The axisymmetric field at (r, zeta), 0 <= zeta <= H, from the boundary-value
// problem solved wavenumber by wavenumber (4 x 4 per xi).
struct AxisymmetricField {
  double szz = 0;       // sigma_zz, compression positive
  double srz = 0;       // sigma_rz (toolkit frame; = sigma_xz at y = 0, x = r > 0)
  double inplane_trace = 0;  // sigma_rr + sigma_theta = sigma_xx + sigma_yy
  double u_r = 0;       // radial displacement (outwards positive)
  double u_z = 0;       // vertical displacement, z up
};
AxisymmetricField layer_field(const Layer& layer, double r, double zeta);
// Its sigma_zz alone (one Hankel integral instead of five): what the kernel
// average of the layer (compare/map_smoothing.hpp) tabulates on every depth.
double layer_szz(const Layer& layer, double r, double zeta);

// The Hankel-space coefficients (per unit F, tension positive as in Love's
// formulae) of sigma_zz, sigma_rz, the in-plane trace, 2G u_zeta and 2G u_r
// at depth zeta and wavenumber xi; exposed for tests.
struct LayerTransforms {
  double szz = 0, srz = 0, trace = 0, uz_2g = 0, ur_2g = 0;
};
LayerTransforms layer_transforms(const Layer& layer, double xi, double zeta);
// The same for the half-space (H -> infinity), in closed form.
LayerTransforms halfspace_transforms(double nu, double xi, double zeta);

}  // namespace cvd::compare
