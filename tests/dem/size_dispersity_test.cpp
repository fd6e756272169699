// Size polydispersity (dem/size_dispersity.hpp): the transforms against
// libm and the moments the laws promise (statistical checks with tolerances
// from the sample size), the packing against the geometry docs/model.md §2
// states (no overlap at the start, masses as the cube of the diameter), and
// the scene hash of a monodisperse scene against the one the binary of main
// recorded before the keys existed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "app/scene.hpp"
#include "dem/derived.hpp"
#include "dem/packing.hpp"
#include "dem/size_dispersity.hpp"

namespace cvd::dem {
namespace {

DemConfig scene(const std::string& toml) { return app::parse_scene_string(toml, "<test>").dem; }

TEST(SizeDispersity, GaussianWeightIsExpOfMinusHalfXSquared) {
  double worst = 0;
  for (int k = 0; k <= 6000; ++k) {
    const double x = -3.0 + 1e-3 * k, ref = std::exp(-0.5 * x * x);
    worst = std::max(worst, std::fabs(gaussian_weight(x) - ref) / ref);
  }
  EXPECT_LT(worst, 1e-13);
}

TEST(SizeDispersity, UnitIntervalIsTheTop53BitsOfTheGenerator) {
  std::mt19937_64 a(5), b(5);
  for (int k = 0; k < 1000; ++k) {
    const double u = unit_interval(a);
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    EXPECT_EQ(u, std::ldexp(static_cast<double>(b() >> 11), -53));
  }
}

// The truncated normal's standard deviation from its closed form
// sqrt(1 - 2 k phi(k) / (2 Phi(k) - 1)) with libm's erf and exp.
TEST(SizeDispersity, TruncatedGaussianSdIsTheClosedForm) {
  const double k = gaussian_truncation, phi = std::exp(-0.5 * k * k) / std::sqrt(2 * M_PI);
  const double mass = std::erf(k / std::sqrt(2.0));
  EXPECT_NEAR(truncated_gaussian_sd, std::sqrt(1 - 2 * k * phi / mass), 1e-15);
}

struct Moments {
  double mean = 0, sd = 0, lo = 1e300, hi = -1e300;
};
Moments moments(const std::vector<double>& v) {
  Moments m;
  for (double x : v) {
    m.mean += x;
    m.lo = std::min(m.lo, x);
    m.hi = std::max(m.hi, x);
  }
  m.mean /= static_cast<double>(v.size());
  for (double x : v) m.sd += (x - m.mean) * (x - m.mean);
  m.sd = std::sqrt(m.sd / static_cast<double>(v.size() - 1));
  return m;
}

// Mean 1 and standard deviation `spread` within 5 standard errors of the
// sample: SE(mean) = spread / sqrt(N), SE(sd) = spread sqrt((kurtosis - 1) / (4 N))
// (kurtosis 9/5 uniform, at most 3 for the truncated normal); every draw
// inside the stated bounds.
void expect_moments(SizeDistribution law, double kurtosis) {
  const std::size_t n = 200000;
  const double spread = 0.1;
  const SizeDispersity s{spread, law, 42};
  const auto r = draw_diameter_ratios(n, s);
  const Moments m = moments(r);
  const double se_mean = spread / std::sqrt(double(n)), se_sd = spread * std::sqrt((kurtosis - 1) / (4.0 * n));
  std::printf("N = %zu: mean %.6f (5 SE %.2g), sd %.6f (5 SE %.2g), range [%.4f, %.4f]\n", n, m.mean,
              5 * se_mean, m.sd, 5 * se_sd, m.lo, m.hi);
  EXPECT_LT(std::fabs(m.mean - 1.0), 5 * se_mean);
  EXPECT_LT(std::fabs(m.sd - spread), 5 * se_sd);
  EXPECT_GE(m.lo, smallest_diameter_ratio(s));
  EXPECT_LE(m.hi, largest_diameter_ratio(s));
  // The draws reach close to the bounds (within 1 % of the half-width).
  const double half = half_width_in_spreads(law) * spread;
  if (law == SizeDistribution::uniform) {
    EXPECT_LT(m.lo, 1 - 0.99 * half);
    EXPECT_GT(m.hi, 1 + 0.99 * half);
  }
}

TEST(SizeDispersity, UniformLawHasTheAskedMeanAndSpread) { expect_moments(SizeDistribution::uniform, 1.8); }
TEST(SizeDispersity, GaussianLawHasTheAskedMeanAndSpread) { expect_moments(SizeDistribution::gaussian, 3.0); }

// The shape: the fraction within one standard deviation of the mean is the
// truncated normal's, (2 Phi(sd_k) - 1) / (2 Phi(3) - 1) with sd_k the
// truncated sd in sigmas (0.683 untruncated), not the uniform law's 0.577;
// within 5 binomial standard errors.
TEST(SizeDispersity, GaussianLawIsNormalInside) {
  const std::size_t n = 200000;
  const SizeDispersity s{0.05, SizeDistribution::gaussian, 7};
  const auto r = draw_diameter_ratios(n, s);
  std::size_t inside = 0;
  for (double x : r) inside += std::fabs(x - 1) < s.spread;
  const double p = std::erf(truncated_gaussian_sd / std::sqrt(2.0)) / std::erf(3 / std::sqrt(2.0));
  const double frac = double(inside) / n, se = std::sqrt(p * (1 - p) / n);
  std::printf("within one sd: %.5f, truncated normal %.5f (5 SE %.2g)\n", frac, p, 5 * se);
  EXPECT_LT(std::fabs(frac - p), 5 * se);
}

TEST(SizeDispersity, DrawRepeatsForASeedAndDiffersForAnother) {
  for (auto law : {SizeDistribution::uniform, SizeDistribution::gaussian}) {
    const SizeDispersity a{0.05, law, 3}, b{0.05, law, 4};
    EXPECT_EQ(draw_diameter_ratios(500, a), draw_diameter_ratios(500, a));
    EXPECT_NE(draw_diameter_ratios(500, a), draw_diameter_ratios(500, b));
    // A longer draw begins with the shorter one (one value per site in order).
    const auto longer = draw_diameter_ratios(800, a), shorter = draw_diameter_ratios(500, a);
    EXPECT_TRUE(std::equal(shorter.begin(), shorter.end(), longer.begin()));
  }
  EXPECT_EQ(draw_diameter_ratios(10, SizeDispersity{}), std::vector<double>(10, 1.0));
}

// A 3 x 3 x 4 box of spread sizes.
std::string spread_scene(const char* law) {
  return std::string("[box]\nn = 3\nlayers = 4\nsize_spread = 0.1\nsize_seed = 2\nsize_distribution = \"") + law +
         "\"\n";
}

// docs/model.md §2: the sites are the largest possible diameter apart, so no
// sphere touches another or a wall at the start; each mass is m (d_i/d)^3.
TEST(SizeDispersity, PackingStartsWithoutOverlapAndMassesScaleAsTheCube) {
  for (const char* law : {"uniform", "gaussian"}) {
    const DemConfig c = scene(spread_scene(law));
    const Particles p = fcc_packing(c);
    ASSERT_EQ(p.size(), 2u * 3 * 3 * 4);
    const double s = site_diameter(c.particle);
    EXPECT_GT(s, 1.0);
    EXPECT_DOUBLE_EQ(lattice_constant(c.particle), std::sqrt(2.0) * s);
    bool spread = false;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double di = 2 * p.radius[i];
      spread |= std::fabs(di - 1) > 1e-3;
      EXPECT_NEAR(p.mass[i], di * di * di, 1e-15);
      EXPECT_GE(di, smallest_diameter(c.particle));
      EXPECT_LE(di, s);
      for (const auto& w : box_walls(c)) {
        const double centre = w.axis == 0 ? p.x[i] : w.axis == 1 ? p.y[i] : p.z[i];
        EXPECT_GE(w.sign * (centre - w.position), p.radius[i]) << "particle " << i << " overlaps a wall";
      }
      for (std::size_t j = i + 1; j < p.size(); ++j) {
        const double r = std::hypot(p.x[i] - p.x[j], p.y[i] - p.y[j], p.z[i] - p.z[j]);
        EXPECT_GE(r, p.radius[i] + p.radius[j]) << i << " and " << j << " overlap";
      }
    }
    EXPECT_TRUE(spread);
  }
}

// A site's diameter does not depend on which other sites are vacant.
TEST(SizeDispersity, VacanciesLeaveTheOtherSitesDiameters) {
  const DemConfig full = scene(spread_scene("uniform"));
  DemConfig holes = full;
  holes.box.vacancy_fraction = 0.2;
  const Particles a = fcc_packing(full), b = fcc_packing(holes);
  ASSERT_LT(b.size(), a.size());
  std::size_t matched = 0;
  for (std::size_t i = 0; i < b.size(); ++i)
    for (std::size_t j = 0; j < a.size(); ++j)
      if (a.x[j] == b.x[i] && a.y[j] == b.y[i] && a.z[j] == b.z[i]) {
        EXPECT_EQ(a.radius[j], b.radius[i]);
        ++matched;
      }
  EXPECT_EQ(matched, b.size());
}

// Equal spheres: the size keys at their defaults, or with a spread of 0,
// change neither the packing (bit for bit) nor the resolved scene.
TEST(SizeDispersity, MonodisperseSceneIsUnchangedByTheKeys) {
  const std::string base = "[box]\nn = 3\nlayers = 4\n";
  const app::Scene plain = app::parse_scene_string(base, "<test>");
  const app::Scene keyed =
      app::parse_scene_string(base + "size_spread = 0\nsize_distribution = \"gaussian\"\nsize_seed = 9\n", "<test>");
  EXPECT_EQ(app::resolved_scene_toml(plain), app::resolved_scene_toml(keyed));
  EXPECT_EQ(app::scene_hash(plain), app::scene_hash(keyed));
  EXPECT_EQ(app::resolved_scene_toml(plain).find("size_"), std::string::npos);
  const Particles p = fcc_packing(plain.dem), q = fcc_packing(keyed.dem);
  EXPECT_EQ(p.x, q.x);
  EXPECT_EQ(p.z, q.z);
  EXPECT_EQ(p.radius, std::vector<double>(p.size(), 0.5));
  EXPECT_EQ(p.mass, std::vector<double>(p.size(), 1.0));
  EXPECT_EQ(site_diameter(plain.dem.particle), 1.0);
}

// A run directory of main written before the size keys existed keeps its
// scene hash: the resolved scene it recorded hashes to the value its
// dem/summary.json holds.
TEST(SizeDispersity, RecordedRunKeepsItsSceneHash) {
  const std::string path = std::string(CVD_SOURCE_DIR) + "/tests/dem/recorded/sizes_mu1_box_n_7.resolved.toml";
  const app::Scene s = app::parse_scene_file(path);
  EXPECT_EQ(app::scene_hash_text(app::scene_hash(s)), "05feceebde236110");
}

TEST(SizeDispersity, ResolvedSceneKeepsTheKeys) {
  const app::Scene s = app::parse_scene_string(spread_scene("gaussian"), "<test>");
  const app::Scene r = app::parse_scene_string(app::resolved_scene_toml(s), "<resolved>");
  EXPECT_EQ(r.dem.particle.size.spread, 0.1);
  EXPECT_EQ(r.dem.particle.size.distribution, SizeDistribution::gaussian);
  EXPECT_EQ(r.dem.particle.size.seed, 2u);
  EXPECT_EQ(app::scene_hash(r), app::scene_hash(s));
}

// A settled polydisperse state is recognised by its radii, however far the
// spheres fell; a state numbered otherwise (two particles swapped) is not.
TEST(SizeDispersity, SettledStateIsMatchedToItsSitesByTheRadii) {
  const DemConfig c = scene(spread_scene("uniform"));
  const Particles sites = fcc_packing(c);
  Particles fallen = sites;
  for (double& z : fallen.z) z -= 0.8;  // farther than d/2
  EXPECT_EQ(first_particle_off_its_site(sites, fallen, c.particle.diameter), -1);
  Particles swapped = fallen;
  std::swap(swapped.radius[3], swapped.radius[10]);
  EXPECT_EQ(first_particle_off_its_site(sites, swapped, c.particle.diameter), 3);
  // Equal spheres keep the test on the positions.
  const DemConfig equal = scene("[box]\nn = 3\nlayers = 4\n");
  const Particles lattice = fcc_packing(equal);
  Particles moved = lattice;
  moved.z[5] -= 0.8;
  EXPECT_EQ(first_particle_off_its_site(lattice, moved, 1.0), 5);
}

}  // namespace
}  // namespace cvd::dem
