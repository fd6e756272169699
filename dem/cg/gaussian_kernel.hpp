#pragma once
// The Gaussian coarse-graining kernel of docs/model.md §6 and its
// normalisations, defined once for the coarse-graining (dem/cg) and for the
// comparison's averages of continuum fields (compare/), so that both smooth
// with exactly the same kernel. w = omega is the width (the standard
// deviation is w / sqrt 2), c = cutoff the truncation radius in units of w.
//
//   3-D:  phi(R)   = exp(-|R|^2 / w^2) / (pi^(3/2) w^3 M3(c)),  |R| < c w,
//         M3(c)    = erf(c) - (2 / sqrt pi) c exp(-c^2),
//         the untruncated kernel's mass inside the sphere, so that the
//         truncated kernel still integrates to one;
//   line: the same kernel integrated along a contact branch of length |b|
//         (dem/cg/kernel.hpp) carries 1 / (2 pi w^2 M3(c) |b|);
//   2-D:  phi_2(R) = exp(-R^2 / w^2) / (pi w^2 M2(c)),  R < c w,
//         M2(c)    = 1 - exp(-c^2)   (the wall force maps, docs/model.md §6);
//   1-D:  g(x)     = exp(-x^2 / w^2) / (sqrt(pi) w), untruncated: the
//         kernel's marginal along one axis.
#include <cmath>

namespace cvd::cg::gaussian {

inline constexpr double pi = 3.14159265358979323846;
inline constexpr double two_over_sqrt_pi = 1.12837916709551257390;
inline constexpr double sqrt_pi = 1.77245385090551602730;

// M3(c): mass of the untruncated 3-D kernel inside |R| < c w.
inline double mass_inside_sphere(double c) { return std::erf(c) - two_over_sqrt_pi * c * std::exp(-c * c); }

// M2(c): mass of the untruncated 2-D kernel inside R < c w.
inline double mass_inside_disc(double c) { return 1.0 - std::exp(-c * c); }

// 1 / (pi^(3/2) w^3 M3(c)): phi(R) = norm_3d exp(-|R|^2/w^2) inside the sphere.
inline double norm_3d(double w, double c) { return 1.0 / (std::pow(pi, 1.5) * w * w * w * mass_inside_sphere(c)); }

// phi_c at |R|^2 = r2: norm exp(-r2 inv_w2) strictly inside the cutoff
// sphere (radius2 = (c w)^2), nothing outside; norm = norm_3d(w, c).
inline double truncated_weight(double r2, double radius2, double inv_w2, double norm) {
  return r2 < radius2 ? norm * std::exp(-r2 * inv_w2) : 0.0;
}

// 1 / (2 pi w^2 M3(c)): the line term's factor (times 1/|b|).
inline double line_norm(double w, double c) { return 1.0 / (2.0 * pi * w * w * mass_inside_sphere(c)); }

// 1 / (pi w^2 M2(c)): phi_2(R) = norm_2d exp(-R^2/w^2) inside the disc.
inline double norm_2d(double w, double c) { return 1.0 / (pi * w * w * mass_inside_disc(c)); }

// 1 / (sqrt(pi) w): the untruncated 1-D marginal's factor.
inline double norm_1d(double w) { return 1.0 / (sqrt_pi * w); }

}  // namespace cvd::cg::gaussian
