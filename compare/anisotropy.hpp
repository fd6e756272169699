#pragma once
// Anisotropy of a map on a horizontal plane (docs/comparison.md
// "Anisotropy"): profiles along the x axis, the y axis and both diagonals,
// the four-fold Fourier amplitude on the circle of the largest response,
// and the shape class with "four-fold" beside one-peak and two-peak (ring).
#include <optional>
#include <string>

#include "compare/profile.hpp"

namespace cvd::compare {

// A profile along a line through the load axis at angle `angle` to x: the
// points within `half_width` of the line, binned by their distance from the
// axis along it (both halves of the line together), as circular_profile.
Profile line_profile(const ScalarMap& m, double angle, double bin, double r_max, double half_width);

// The grid spacing of a map: the smallest positive step between its
// distinct x or y coordinates (0 for a map of one point).
double map_spacing(const ScalarMap& m);

// The x axis (0), the y axis (pi/2), the diagonal x = y (pi/4) and the
// antidiagonal x = -y (3 pi/4).
struct DirectionalProfiles {
  Profile x_axis, y_axis, diagonal, antidiagonal;
};
DirectionalProfiles directional_profiles(const ScalarMap& m, double bin, double r_max, double half_width);

// The harmonics of a map on the circle r = R: a least-squares fit over the
// annulus |r - R| <= half_width of
//   f = sum_{m=0..4} [(a_m + a'_m (r - R)) cos m theta + (b_m + b'_m (r - R)) sin m theta]
// (b_0 = b'_0 = 0), theta measured from the x axis. The anisotropy number is
//   A4 = sqrt(a_4^2 + b_4^2) / a_0,
// the cos 4 theta amplitude relative to the mean on the circle: a map
// g(r) (1 + a cos 4 theta) gives A4 = a at every radius. signed_a4 = a_4 / a_0
// is positive where the four maxima lie on the axes, negative where they lie
// on the diagonals.
struct FourFold {
  double radius = 0;      // R [d]
  double half_width = 0;  // of the annulus [d]
  double mean = 0;        // a_0
  double amplitude = 0;   // A4 (NaN when a_0 <= 0: not defined)
  double signed_a4 = 0;   // a_4 / a_0
  double b4 = 0;          // b_4 / a_0 (zero for a map symmetric about the axes)
  double a2 = 0;          // sqrt(a_2^2 + b_2^2) / a_0: two-fold part (a rectangular box)
  std::size_t points = 0;
};
// Throws std::invalid_argument when the annulus holds fewer than 40 points.
FourFold four_fold(const ScalarMap& m, double radius, double half_width);

// The circle the anisotropy number is measured on: the radius of the
// circular profile's largest value where that lies off the axis (two-peak
// by classify_shape with dip_threshold); for a
// one-peak profile (largest on the axis) the radius where it falls to half
// its maximum, else to three quarters, else half of r_max.
struct AnisotropyCircle {
  double radius = 0;
  std::string chosen_as;  // "largest response", "half maximum", ...
};
AnisotropyCircle anisotropy_circle(const Profile& p, double r_max, double dip_threshold = 0.02);

// The shape class of a map: classify_shape of its circular profile, made
// "four-fold" where that profile's maximum lies off the axis (two-peak) and
// A4 on its circle is at least four_fold_threshold. The four-fold numbers
// are kept for every class.
struct MapShape {
  Shape shape;
  AnisotropyCircle circle;
  std::optional<FourFold> anisotropy;  // absent where the annulus is too sparse
};
MapShape classify_map(const ScalarMap& m, double bin, double r_max, double dip_threshold = 0.02,
                      double four_fold_threshold = 0.1);

}  // namespace cvd::compare
