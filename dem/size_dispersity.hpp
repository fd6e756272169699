#pragma once
// Size polydispersity of the array (docs/model.md §2 and §9, docs/scenes.md
// [box]): each lattice site holds a sphere whose diameter is drawn from a
// named distribution of mean d and relative standard deviation
// `spread`, by a seeded draw that gives the same diameters on every
// platform and compiler, so a polydisperse run repeats bit for bit.
//
// The draw: one std::mt19937_64 seeded with particle.size.seed (a generator
// whose output sequence the C++ standard fixes), one diameter per site in
// the canonical site order of dem/vacancies.hpp (a vacant site's diameter
// is drawn and not used, so the diameters do not depend on the vacancies).
// The transforms are this file's own (std:: distributions are not portable
// across standard libraries) and use only +, -, *, / in a file compiled
// without FMA contraction:
// - uniform: d_i = d (1 + sqrt(3) spread (2u - 1)), u = unit_interval();
//   the standard deviation of a uniform law of half-width h is h / sqrt(3);
// - gaussian: the normal law truncated at gaussian_truncation = 3 of its
//   sigmas, drawn by rejection (x uniform in [-3, 3), kept when a second
//   uniform falls below exp(-x^2/2), that weight from gaussian_weight), and
//   scaled so that the truncated law's standard deviation is `spread`:
//   d_i = d (1 + spread x / truncated_gaussian_sd).
// Either law is symmetric about 1, so the mean diameter is d.
#include <cstdint>
#include <random>
#include <vector>

#include "dem/config.hpp"

namespace cvd::dem {

// The truncation of the gaussian, in sigmas of the untruncated law.
inline constexpr double gaussian_truncation = 3.0;
// Standard deviation of the standard normal law truncated at +-3:
// sqrt(1 - 2 k phi(k) / (2 Phi(k) - 1)), k = 3.
inline constexpr double truncated_gaussian_sd = 0.9865783925581086;

// A uniform double in [0, 1): the top 53 bits of one output.
double unit_interval(std::mt19937_64& generator);

// exp(-x^2/2) for |x| <= 3 from +, -, *, / alone: the degree-13 Taylor
// polynomial of exp(-t/16), t = x^2/2, raised to the 16th power by four
// squarings (relative error below 1e-13 on [-3, 3]).
double gaussian_weight(double x);

// The largest |d_i/d - 1| the distribution can give, in units of the
// spread: sqrt(3) (uniform), 3 / truncated_gaussian_sd (gaussian).
double half_width_in_spreads(SizeDistribution distribution);

// Bounds of d_i / d: 1 +- half_width_in_spreads x spread (1 for equal spheres).
double largest_diameter_ratio(const SizeDispersity& s);
double smallest_diameter_ratio(const SizeDispersity& s);

// d_i / d for `count` sites in canonical order, drawn as described above
// (all 1 when spread = 0).
std::vector<double> draw_diameter_ratios(std::size_t count, const SizeDispersity& s);

}  // namespace cvd::dem
