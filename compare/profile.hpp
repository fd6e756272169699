#pragma once
// Maps on a horizontal plane, their circular profiles about the load axis,
// the width at half maximum and the shape class (docs/model.md §8).
#include <functional>
#include <string>
#include <vector>

namespace cvd::compare {

// A scalar field sampled at points of a horizontal plane (one array per field).
struct ScalarMap {
  std::vector<double> x, y, value;
  std::size_t size() const { return value.size(); }
};

// The same points with other values (a reference evaluated where the map is).
ScalarMap with_values(const ScalarMap& m, std::vector<double> values);
// Evaluate f(r) at every point, r the distance from the load axis x = y = 0.
ScalarMap sample_radial(const ScalarMap& points, const std::function<double(double)>& f);

// Circular average about the axis: bin k holds the points with
// k b <= r < (k+1) b and r <= r_max; r is the mean radius of its points.
// Empty bins are left out.
struct Profile {
  std::vector<double> r, value;
  std::vector<double> r_variance;  // variance of the radii within the bin
  std::vector<int> count;
  std::size_t size() const { return r.size(); }
};
Profile circular_profile(const ScalarMap& m, double bin, double r_max);

// Value on the axis, from a least-squares fit p = c0 + c1 r^2 + c2 r^4 to
// the first (up to) five bins: a profile is even in r.
double axis_value(const Profile& p);

// Full width at half maximum of the profile: the outer radius where it falls
// to half its largest value, by cubic interpolation between bins, doubled.
// A bin mean is f(r_mean) + f''/2 Var(r) + O(b^4); the interpolation uses the
// bin values with that term removed (f'' from the neighbouring bins), which
// takes the width error from O(b^2) to O(b^4). Returns 0 when the profile
// never falls to half within its range (the width is then undefined).
double fwhm(const Profile& p);
// The same at another level: the full width where the profile falls to
// `fraction` of its largest value (fwhm = full_width_at(p, 0.5)).
double full_width_at(const Profile& p, double fraction);

// four_fold is given by classify_map (compare/anisotropy.hpp), which sees the
// whole map; classify_shape, which sees the circular profile only, never does.
enum class ShapeClass { one_peak, two_peak, four_fold };
struct Shape {
  ShapeClass shape = ShapeClass::one_peak;
  double peak = 0;         // the largest profile value (the axis value for one peak)
  double peak_radius = 0;  // where it sits
  double axis = 0;         // axis_value()
  double dip = 0;          // 1 - axis/peak; 0 for one peak
};
// Two-peak (ringed) when the maximum sits off the axis and the central dip
// 1 - axis/peak exceeds dip_threshold (guards against noise on a flat top).
Shape classify_shape(const Profile& p, double dip_threshold = 0.02);
std::string to_string(ShapeClass s);

// Misfit of a against the reference b (same points, same order):
// relative L2 = ||a - b||_2 / ||b||_2 and max = max |a - b| / max |b|.
struct Misfit {
  double relative_l2 = 0;
  double relative_max = 0;
};
Misfit misfit(const std::vector<double>& a, const std::vector<double>& b);
// Maps must share their points (checked to 1e-9 d).
Misfit misfit(const ScalarMap& a, const ScalarMap& b);

}  // namespace cvd::compare
