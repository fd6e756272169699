#include "dem/cg/profile.hpp"

#include <algorithm>
#include <cmath>

namespace cvd::cg {

RadialProfile radial_profile(const Grid& plane, const std::vector<double>& values, double bin) {
  std::vector<double> sum, rsum;
  std::vector<long> count;
  std::size_t k = 0;
  for (int j = 0; j < plane.nv; ++j)
    for (int i = 0; i < plane.nu; ++i, ++k) {
      const Vec3 p = plane.point(i, j);
      const double r = std::hypot(p[0], p[1]);
      const auto b = static_cast<std::size_t>(r / bin);
      if (b >= sum.size()) sum.resize(b + 1, 0.0), rsum.resize(b + 1, 0.0), count.resize(b + 1, 0);
      sum[b] += values[k];
      rsum[b] += r;
      ++count[b];
    }
  RadialProfile out;
  for (std::size_t b = 0; b < sum.size(); ++b)
    if (count[b] > 0) {
      out.r.push_back(rsum[b] / static_cast<double>(count[b]));
      out.value.push_back(sum[b] / static_cast<double>(count[b]));
    }
  return out;
}

double profile_peak(const RadialProfile& p) {
  return p.value.empty() ? 0.0 : *std::max_element(p.value.begin(), p.value.end());
}

double full_width_half_max(const RadialProfile& p) {
  const double half = 0.5 * profile_peak(p);
  if (p.value.empty() || !(half > 0)) return 0.0;
  for (std::size_t b = p.value.size() - 1; b > 0; --b)
    if (p.value[b - 1] >= half && p.value[b] < half) {
      const double t = (p.value[b - 1] - half) / (p.value[b - 1] - p.value[b]);
      return 2.0 * (p.r[b - 1] + t * (p.r[b] - p.r[b - 1]));
    }
  return 0.0;
}

}  // namespace cvd::cg
