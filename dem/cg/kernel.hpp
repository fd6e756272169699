#pragma once
// The coarse-graining kernel of physics.md §6 and its line integral.
//
//   phi(R) = exp(-|R|^2 / w^2) / (pi^(3/2) w^3)     (w = omega; std. deviation w/sqrt 2)
//
// truncated at |R| < c = cutoff * w and renormalised by its mass inside that
// sphere, M(c) = erf(c/w) - (2/sqrt pi)(c/w) exp(-c^2/w^2), so that it still
// integrates to one. The point term (mass, kinetic) and the line term
// (contact stress) use the same truncated kernel: the line integral covers
// exactly the part of the branch that lies inside the cutoff sphere.
#include <array>

namespace cvd::cg {

using Vec3 = std::array<double, 3>;

struct Kernel {
  double omega = 1;   // w [d]
  double cutoff = 3;  // c = cutoff * w
  double radius = 3;  // c [d]
  double radius2 = 9;
  double inv_w2 = 1;            // 1 / w^2
  double point_norm = 0;        // 1 / (pi^(3/2) w^3 M)
  double line_norm = 0;         // 1 / (2 pi w^2 M)
  double mass_inside = 1;       // M(c)
};

Kernel make_kernel(double omega, double cutoff);

// Mass of the untruncated 3D kernel inside |R| < c: erf(a) - (2/sqrt pi) a exp(-a^2), a = c/w.
double kernel_mass_inside(double omega, double radius);

// phi_c(R), the truncated, renormalised kernel.
double point_weight(const Kernel& k, const Vec3& R);

// psi = integral over s in [0,1] of phi_c(p + s b) ds: the line term of a
// contact whose branch b runs from the particle centre x_i (p = r - x_i) to
// x_i - b. Closed form (complete the square in s):
//   |p + s b|^2 = h^2 + w^2 u(s)^2,  u(s) = (|b|^2 s + p.b) / (|b| w),
//   psi = exp(-h^2/w^2) [erf(u_b) - erf(u_a)] / (2 pi w^2 |b| M),
// where [s_a, s_b] is the part of [0,1] inside the cutoff sphere (roots of a
// quadratic, taken in the cancellation-free form). Guards: equal-sign u's use
// erfc differences (far field, no cancellation of erf's near 1); a short
// interval (|b|(s_b - s_a) < 1e-3 w, including b -> 0) uses the Taylor series
// of the erf difference about the midpoint, whose leading term is the point
// limit (s_b - s_a) phi_c(p + s_m b).
double line_weight(const Kernel& k, const Vec3& p, const Vec3& b);

}  // namespace cvd::cg
