#include "dem/load_ramp.hpp"

namespace cvd::dem {

double ramped_load(const LoadRamp& r, std::int64_t step) {
  const std::int64_t k = step - r.start;
  if (r.steps <= 0 || k >= r.steps) return r.force;
  if (k <= 0) return 0.0;
  return r.force * (static_cast<double>(k) / static_cast<double>(r.steps));
}

void set_load_on(std::vector<double>& fext_z, double total, const std::vector<long>& loaded) {
  if (loaded.empty()) return;
  const double per = -(total / static_cast<double>(loaded.size()));
  for (long i : loaded) fext_z[static_cast<std::size_t>(i)] = per;
}

}  // namespace cvd::dem
