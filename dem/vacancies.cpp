#include "dem/vacancies.hpp"

#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "dem/derived.hpp"

namespace cvd::dem {

std::uint64_t uniform_index(std::mt19937_64& generator, std::uint64_t n) {
  static_assert(std::mt19937_64::min() == 0 && std::mt19937_64::max() == std::numeric_limits<std::uint64_t>::max());
  // 2^64 mod n, computed without 2^64: (2^64 - n) mod n.
  const std::uint64_t excess = (std::uint64_t{0} - n) % n;
  const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() - excess;  // accept r <= limit
  for (;;) {
    const std::uint64_t r = generator();
    if (r <= limit) return r % n;
  }
}

long vacancy_count(const BoxParameters& b) {
  return static_cast<long>(std::floor(b.vacancy_fraction * static_cast<double>(particle_count(b)) + 0.5));
}

std::vector<bool> draw_vacancies(std::size_t sites, const std::vector<std::size_t>& kept, long count,
                                 std::uint64_t seed) {
  std::vector<bool> vacant(sites, false), keep(sites, false);
  for (std::size_t k : kept) keep.at(k) = true;
  if (count <= 0) return vacant;
  if (static_cast<std::size_t>(count) + kept.size() > sites)
    throw std::invalid_argument("more vacancies than sites that may be emptied");
  std::vector<std::size_t> order(sites);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::mt19937_64 generator(seed);
  long drawn = 0;
  // Fisher-Yates, stopped once enough vacancies are drawn: position t gets a
  // uniform pick among the sites not yet placed.
  for (std::size_t t = 0; t < sites && drawn < count; ++t) {
    const std::size_t pick = t + static_cast<std::size_t>(uniform_index(generator, sites - t));
    std::swap(order[t], order[pick]);
    if (!keep[order[t]]) {
      vacant[order[t]] = true;
      ++drawn;
    }
  }
  return vacant;
}

}  // namespace cvd::dem
