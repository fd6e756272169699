#include "compare/anisotropy.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cvd::compare {
namespace {
const double pi = std::acos(-1.0);
}

Profile line_profile(const ScalarMap& m, double angle, double bin, double r_max, double half_width) {
  const double c = std::cos(angle), s = std::sin(angle);
  // The points near the line, placed on the x axis at their distance along
  // it, so that circular_profile bins them by |along|.
  ScalarMap strip;
  for (std::size_t i = 0; i < m.size(); ++i) {
    const double along = m.x[i] * c + m.y[i] * s, across = -m.x[i] * s + m.y[i] * c;
    if (std::abs(across) > half_width) continue;
    strip.x.push_back(along);
    strip.y.push_back(0.0);
    strip.value.push_back(m.value[i]);
  }
  return circular_profile(strip, bin, r_max);
}

double map_spacing(const ScalarMap& m) {
  double h = 0;
  for (const std::vector<double>* axis : {&m.x, &m.y}) {
    std::vector<double> v = *axis;
    std::sort(v.begin(), v.end());
    for (std::size_t i = 1; i < v.size(); ++i)
      if (const double step = v[i] - v[i - 1]; step > 1e-9 && (h == 0 || step < h)) h = step;
  }
  return h;
}

DirectionalProfiles directional_profiles(const ScalarMap& m, double bin, double r_max, double half_width) {
  return {line_profile(m, 0.0, bin, r_max, half_width), line_profile(m, pi / 2, bin, r_max, half_width),
          line_profile(m, pi / 4, bin, r_max, half_width), line_profile(m, 3 * pi / 4, bin, r_max, half_width)};
}

FourFold four_fold(const ScalarMap& m, double radius, double half_width) {
  if (!(half_width > 0)) throw std::invalid_argument("four_fold: half_width must be positive");
  std::vector<std::size_t> ring;
  for (std::size_t i = 0; i < m.size(); ++i)
    if (std::abs(std::hypot(m.x[i], m.y[i]) - radius) <= half_width) ring.push_back(i);
  constexpr int harmonics = 4;
  constexpr int columns = 2 * (2 * harmonics + 1);  // cos 0..4, sin 1..4, each with a radial slope
  if (ring.size() < 40)
    throw std::invalid_argument("four_fold: fewer than 40 map points within the annulus");
  Eigen::MatrixXd A(static_cast<Eigen::Index>(ring.size()), columns);
  Eigen::VectorXd b(static_cast<Eigen::Index>(ring.size()));
  for (std::size_t k = 0; k < ring.size(); ++k) {
    const std::size_t i = ring[k];
    const double theta = std::atan2(m.y[i], m.x[i]);
    const double t = (std::hypot(m.x[i], m.y[i]) - radius) / half_width;  // in [-1, 1]
    const auto row = static_cast<Eigen::Index>(k);
    int c = 0;
    for (int h = 0; h <= harmonics; ++h) {
      A(row, c++) = std::cos(h * theta);
      A(row, c++) = t * std::cos(h * theta);
      if (h == 0) continue;
      A(row, c++) = std::sin(h * theta);
      A(row, c++) = t * std::sin(h * theta);
    }
    b(row) = m.value[i];
  }
  const Eigen::VectorXd x = A.colPivHouseholderQr().solve(b);
  // Column order: a0 a0' | a1 a1' b1 b1' | a2 a2' b2 b2' | a3 ... | a4 a4' b4 b4'.
  auto cos_of = [&](int h) { return h == 0 ? x(0) : x(2 + 4 * (h - 1)); };
  auto sin_of = [&](int h) { return x(2 + 4 * (h - 1) + 2); };
  FourFold f;
  f.radius = radius;
  f.half_width = half_width;
  f.points = ring.size();
  f.mean = cos_of(0);
  const double nan = std::nan("");
  const bool defined = f.mean > 0;
  f.signed_a4 = defined ? cos_of(4) / f.mean : nan;
  f.b4 = defined ? sin_of(4) / f.mean : nan;
  f.amplitude = defined ? std::hypot(cos_of(4), sin_of(4)) / f.mean : nan;
  f.a2 = defined ? std::hypot(cos_of(2), sin_of(2)) / f.mean : nan;
  return f;
}

AnisotropyCircle anisotropy_circle(const Profile& p, double r_max, double dip_threshold) {
  const Shape s = classify_shape(p, dip_threshold);
  if (s.shape == ShapeClass::two_peak) return {s.peak_radius, "largest response (circular profile's maximum)"};
  if (const double w = fwhm(p); w > 0) return {0.5 * w, "half maximum (one-peak profile)"};
  if (const double w = full_width_at(p, 0.75); w > 0) return {0.5 * w, "three quarters of the maximum (one-peak profile)"};
  return {0.5 * r_max, "half the profile range (one-peak profile that never falls to 3/4)"};
}

MapShape classify_map(const ScalarMap& m, double bin, double r_max, double dip_threshold,
                      double four_fold_threshold) {
  const Profile p = circular_profile(m, bin, r_max);
  MapShape out;
  out.shape = classify_shape(p, dip_threshold);
  out.circle = anisotropy_circle(p, r_max, dip_threshold);
  // Annulus one bin either side of the circle, widened where the map is too sparse there.
  for (double w = bin; w <= 16 * bin && !out.anisotropy; w *= 2) {
    try {
      out.anisotropy = four_fold(m, out.circle.radius, w);
    } catch (const std::invalid_argument&) {
    }
  }
  if (out.shape.shape == ShapeClass::two_peak && out.anisotropy &&
      out.anisotropy->amplitude >= four_fold_threshold)
    out.shape.shape = ShapeClass::four_fold;
  return out;
}

}  // namespace cvd::compare
