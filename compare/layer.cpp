#include "compare/layer.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>
#include <string>

#include "compare/boussinesq.hpp"
#include "compare/quadrature.hpp"

// Love's strain function phi(r, zeta), biharmonic, gives (tension positive,
// zeta into the solid; Timoshenko & Goodier §139):
//   2G u_r = -d2phi/dr dzeta,        2G u_zeta = 2(1-nu) lap phi - d2phi/dzeta2,
//   sigma_zeta = d/dzeta[(2-nu) lap phi - d2phi/dzeta2],
//   tau_rzeta  = d/dr  [(1-nu) lap phi - d2phi/dzeta2],
//   sigma_r + sigma_theta = d/dzeta[2 nu lap phi - (lap phi - d2phi/dzeta2)].
// With phi = integral xi Phi(xi, zeta) J0(xi r) dxi, lap -> D^2 - xi^2 (D = d/dzeta),
// and each field becomes a Hankel integral whose coefficient is
//   sigma_zz:  (1-nu) Phi''' - (2-nu) xi^2 Phi'           (kernel xi J0)
//   sigma_rz:  xi [nu Phi'' + (1-nu) xi^2 Phi]            (kernel xi J1)
//   trace:     2 nu Phi''' + (1-2nu) xi^2 Phi'            (kernel xi J0)
//   2G u_zeta: (1-2nu) Phi'' - 2(1-nu) xi^2 Phi           (kernel xi J0)
//   2G u_r:    xi Phi'                                    (kernel xi J1)
// The biharmonic in Hankel space gives
//   Phi = (A + B zeta) e^{-xi zeta} + (C + D zeta) e^{-xi (H - zeta)},
// written with decaying exponentials only, so that the 4 x 4 system stays
// well scaled for large xi H. Boundary conditions: at zeta = 0 the point load,
// Hankel transform F/(2 pi), so sigma_zz = -F/(2pi) and tau = 0; at the base
// u_zeta = 0 and either tau = 0 (smooth) or u_r = 0 (bonded).
//
// Bonded-base transfer function: solving those four equations symbolically
// (sympy; the smooth case reproduces docs/model.md's K(s) exactly) and putting
// K = -sigma_zz(H) / (F/2pi) gives, with k = 3 - 4 nu and s = xi H,
//   K(s) = 8 (1-nu) [2 (1-nu) cosh s + s sinh s] / [2 k cosh 2s + 1 + k^2 + 4 s^2].
// K(0) = 16 (1-nu)^2 / (1+k)^2 = 1 (force balance); the numerical 4 x 4 solve
// below is the independent check (tests/compare/layer_test.cpp).

namespace cvd::compare {
namespace {
constexpr double pi = 3.14159265358979323846;

// Row vectors of xi^3 Phi, xi^2 Phi', xi Phi'', Phi''' in the unknowns
// (xi^3 A, xi^2 B, xi^3 C, xi^2 D), at t = xi zeta, T = xi H.
struct PhiRows {
  Eigen::RowVector4d p0, p1, p2, p3;
};
PhiRows phi_rows(double t, double T) {
  const double e1 = std::exp(-t), e2 = std::exp(-(T - t));
  PhiRows r;
  r.p0 << e1, t * e1, e2, t * e2;
  r.p1 << -e1, (1 - t) * e1, e2, (1 + t) * e2;
  r.p2 << e1, (t - 2) * e1, e2, (2 + t) * e2;
  r.p3 << -e1, (3 - t) * e1, e2, (3 + t) * e2;
  return r;
}

Eigen::Vector4d layer_coefficients(const Layer& L, double xi) {
  const double nu = L.nu, T = xi * L.thickness;
  const PhiRows top = phi_rows(0, T), base = phi_rows(T, T);
  Eigen::Matrix4d M;
  M.row(0) = (1 - nu) * top.p3 - (2 - nu) * top.p1;  // sigma_zz(0) = -1/(2 pi)
  M.row(1) = nu * top.p2 + (1 - nu) * top.p0;        // tau(0) = 0
  M.row(2) = (1 - 2 * nu) * base.p2 - 2 * (1 - nu) * base.p0;  // u_zeta(H) = 0
  if (L.base == BaseCondition::smooth)
    M.row(3) = nu * base.p2 + (1 - nu) * base.p0;  // tau(H) = 0
  else
    M.row(3) = base.p1;  // u_r(H) = 0
  Eigen::Vector4d rhs(-1.0 / (2 * pi), 0, 0, 0);
  // Partial pivoting suffices: the decaying exponentials keep M's rows of
  // order 1 for every xi H (the check against K(s) in tests/compare/layer_test.cpp).
  return M.partialPivLu().solve(rhs);
}

LayerTransforms transforms_from(const PhiRows& p, const Eigen::Vector4d& c, double nu, double xi) {
  const double P0 = p.p0 * c, P1 = p.p1 * c, P2 = p.p2 * c, P3 = p.p3 * c;
  // Undo the xi scaling of the unknowns: xi^3 Phi = P0, xi^2 Phi' = P1,
  // xi Phi'' = P2, Phi''' = P3.
  LayerTransforms t;
  t.szz = (1 - nu) * P3 - (2 - nu) * P1;
  t.srz = nu * P2 + (1 - nu) * P0;
  t.trace = 2 * nu * P3 + (1 - 2 * nu) * P1;
  t.uz_2g = ((1 - 2 * nu) * P2 - 2 * (1 - nu) * P0) / xi;
  t.ur_2g = P1 / xi;
  return t;
}
}  // namespace

double base_transfer_smooth(double s) {
  if (s < 20) return 2 * (std::sinh(s) + s * std::cosh(s)) / (std::sinh(2 * s) + 2 * s);
  // Same, multiplied through by 2 e^{-2s} to avoid overflow.
  const double e1 = std::exp(-s), e3 = std::exp(-3 * s);
  return 2 * ((1 + s) * e1 - (1 - s) * e3) / (1 - std::exp(-4 * s) + 4 * s * std::exp(-2 * s));
}

double base_transfer_bonded(double s, double nu) {
  const double k = 3 - 4 * nu;
  if (s < 20)
    return 8 * (1 - nu) * (2 * (1 - nu) * std::cosh(s) + s * std::sinh(s)) /
           (2 * k * std::cosh(2 * s) + 1 + k * k + 4 * s * s);
  const double e1 = std::exp(-s), e3 = std::exp(-3 * s);  // times e^{-2s}, as above
  return 8 * (1 - nu) * ((1 - nu) * (e1 + e3) + 0.5 * s * (e1 - e3)) /
         (k * (1 + std::exp(-4 * s)) + (1 + k * k + 4 * s * s) * std::exp(-2 * s));
}

double base_transfer(const Layer& layer, double s) {
  return layer.base == BaseCondition::smooth ? base_transfer_smooth(s)
                                             : base_transfer_bonded(s, layer.nu);
}

double layer_base_szz(const Layer& L, double r) {
  HankelOptions o;
  o.xi_scale = 1.0 / L.thickness;
  // The integral is of order 1/H^2; below 1e-15 of that nothing counts.
  o.abs_tol = 1e-15 / (L.thickness * L.thickness);
  const double I = hankel_integral([&](double xi) { return xi * base_transfer(L, xi * L.thickness); },
                                   0, r, o);
  return L.force / (2 * pi) * I;
}

LayerTransforms layer_transforms(const Layer& L, double xi, double zeta) {
  return transforms_from(phi_rows(xi * zeta, xi * L.thickness), layer_coefficients(L, xi), L.nu, xi);
}

LayerTransforms halfspace_transforms(double nu, double xi, double zeta) {
  // Phi = (A + B zeta) e^{-xi zeta} with xi^2 B = -1/(2pi) and xi^3 A = 2 nu xi^2 B
  // (no shear and sigma_zz = -1/(2pi) at zeta = 0). The base term is absent.
  const double T = 1e300;  // e^{-(T - t)} = 0
  Eigen::Vector4d c(2 * nu * (-1.0 / (2 * pi)), -1.0 / (2 * pi), 0, 0);
  return transforms_from(phi_rows(xi * zeta, T), c, nu, xi);
}

namespace {
// The base's reflection (layer minus half-space): its Hankel coefficients
// decay like e^{-xi (2H - zeta)}, a fast, absolutely convergent integral even
// near the loaded surface. One set of quadrature options for every component.
HankelOptions reflection_options(const Layer& L, double zeta, const char* who) {
  if (!(zeta >= 0 && zeta <= L.thickness))
    throw std::invalid_argument(std::string(who) + ": depth outside the layer");
  HankelOptions o;
  o.xi_scale = 1.0 / (2 * L.thickness - zeta);
  o.rel_tol = 1e-11;
  o.abs_tol = 1e-15 / (L.thickness * L.thickness);
  return o;
}

// Integral over xi of xi (layer - half-space).*member J_order(xi r).
double reflection_integral(const Layer& L, double r, double zeta, double LayerTransforms::*member, int order,
                           const HankelOptions& o) {
  return hankel_integral(
      [&](double xi) {
        const LayerTransforms a = layer_transforms(L, xi, zeta), b = halfspace_transforms(L.nu, xi, zeta);
        return xi * (a.*member - b.*member);
      },
      order, r, o);
}
}  // namespace

double layer_szz(const Layer& L, double r, double zeta) {
  // As layer_field below, sigma_zz only (one Hankel integral instead of five).
  const HankelOptions o = reflection_options(L, zeta, "layer_szz");
  const double d_szz = reflection_integral(L, r, zeta, &LayerTransforms::szz, 0, o);
  return boussinesq_stress(HalfSpace{L.force, L.nu, L.shear_modulus}, r, 0, zeta).zz - L.force * d_szz;
}

AxisymmetricField layer_field(const Layer& L, double r, double zeta) {
  // Layer = half-space (closed form) + the base's reflection.
  const HankelOptions o = reflection_options(L, zeta, "layer_field");
  auto d = [&](double LayerTransforms::*member, int order) {
    return reflection_integral(L, r, zeta, member, order, o);
  };
  const double d_szz = d(&LayerTransforms::szz, 0);
  const double d_srz = r > 0 ? d(&LayerTransforms::srz, 1) : 0.0;
  const double d_tr = d(&LayerTransforms::trace, 0);
  const double d_uz = d(&LayerTransforms::uz_2g, 0);
  const double d_ur = r > 0 ? d(&LayerTransforms::ur_2g, 1) : 0.0;

  const HalfSpace h{L.force, L.nu, L.shear_modulus};
  const Stress s = boussinesq_stress(h, r, 0, zeta);
  const Displacement u = boussinesq_displacement(h, r, 0, zeta);
  const double F = L.force, G2 = 2 * L.shear_modulus;
  AxisymmetricField f;
  // Love's coefficients are tension positive with zeta down: negate sigma_zz
  // and the trace; tau_{r zeta} (tension) equals sigma_rz (compression, z up);
  // u_zeta is -u_z.
  f.szz = s.zz - F * d_szz;
  f.srz = s.xz + F * d_srz;
  f.inplane_trace = s.xx + s.yy - F * d_tr;
  f.u_z = u.z - F * d_uz / G2;
  f.u_r = u.x + F * d_ur / G2;
  return f;
}

}  // namespace cvd::compare
