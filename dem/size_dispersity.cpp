#include "dem/size_dispersity.hpp"

#include <limits>

namespace cvd::dem {

double unit_interval(std::mt19937_64& generator) {
  static_assert(std::mt19937_64::min() == 0 && std::mt19937_64::max() == std::numeric_limits<std::uint64_t>::max());
  return static_cast<double>(generator() >> 11) * 0x1p-53;
}

double gaussian_weight(double x) {
  const double y = 0.03125 * x * x;  // t / 16, t = x^2 / 2
  // Horner for sum_{n <= 13} (-y)^n / n!.
  double p = 1.0;
  for (int n = 13; n >= 1; --n) p = 1.0 - y * p / n;
  for (int k = 0; k < 4; ++k) p *= p;
  return p;
}

double half_width_in_spreads(SizeDistribution distribution) {
  return distribution == SizeDistribution::uniform ? 1.7320508075688772 : gaussian_truncation / truncated_gaussian_sd;
}

double largest_diameter_ratio(const SizeDispersity& s) {
  return s.spread > 0 ? 1.0 + half_width_in_spreads(s.distribution) * s.spread : 1.0;
}

double smallest_diameter_ratio(const SizeDispersity& s) {
  return s.spread > 0 ? 1.0 - half_width_in_spreads(s.distribution) * s.spread : 1.0;
}

std::vector<double> draw_diameter_ratios(std::size_t count, const SizeDispersity& s) {
  std::vector<double> ratio(count, 1.0);
  if (!(s.spread > 0)) return ratio;
  std::mt19937_64 generator(s.seed);
  const double sqrt3 = 1.7320508075688772;
  for (double& r : ratio) {
    if (s.distribution == SizeDistribution::uniform) {
      r = 1.0 + sqrt3 * s.spread * (2.0 * unit_interval(generator) - 1.0);
      continue;
    }
    double x;
    do x = gaussian_truncation * (2.0 * unit_interval(generator) - 1.0);
    while (!(unit_interval(generator) < gaussian_weight(x)));
    r = 1.0 + s.spread * x / truncated_gaussian_sd;
  }
  return ratio;
}

}  // namespace cvd::dem
