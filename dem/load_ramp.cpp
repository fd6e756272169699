#include "dem/load_ramp.hpp"

namespace cvd::dem {

double ramp_fraction(const LoadRamp& r, std::int64_t step) {
  const std::int64_t k = step - r.start;
  if (r.steps <= 0 || k >= r.steps) return 1.0;
  if (k <= 0) return 0.0;
  return static_cast<double>(k) / static_cast<double>(r.steps);
}

void set_load_on(std::vector<double>& fext_z, double force, double fraction, const std::vector<long>& loaded) {
  if (loaded.empty()) return;
  const double per = -(force / static_cast<double>(loaded.size())) * fraction;
  for (long i : loaded) fext_z[static_cast<std::size_t>(i)] = per;
}

}  // namespace cvd::dem
