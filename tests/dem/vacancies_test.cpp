// Vacancies (dem/vacancies.hpp): the generator against the value the C++
// standard fixes for it, the uniform pick against the counts a uniform
// distribution gives, and the packing's vacancies against what the draw
// promises (count, loaded sites kept, a subset of the lattice sites, the
// same sites for the same seed).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "app/scene.hpp"
#include "dem/derived.hpp"
#include "dem/packing.hpp"
#include "dem/vacancies.hpp"

namespace cvd::dem {
namespace {

DemConfig scene(const std::string& toml) { return app::parse_scene_string(toml, "<test>").dem; }

using Position = std::tuple<double, double, double>;
std::vector<Position> positions(const Particles& p) {
  std::vector<Position> out;
  for (std::size_t i = 0; i < p.size(); ++i) out.emplace_back(p.x[i], p.y[i], p.z[i]);
  return out;
}

// [rand.predef]: the 10000th consecutive output of a default-constructed
// mt19937_64 is 9981545732273789042 on every conforming implementation.
TEST(Vacancies, GeneratorIsTheStandardsMt19937_64) {
  std::mt19937_64 g;
  g.discard(9999);
  EXPECT_EQ(g(), 9981545732273789042ULL);
}

TEST(Vacancies, UniformIndexGivesEveryValueEquallyOften) {
  std::mt19937_64 g(3);
  const int n = 6, draws = 60000;
  std::vector<int> count(n, 0);
  for (int k = 0; k < draws; ++k) {
    const std::uint64_t v = uniform_index(g, n);
    ASSERT_LT(v, static_cast<std::uint64_t>(n));
    ++count[v];
  }
  // Binomial(draws, 1/n): mean 10000, standard deviation 91.3.
  const double mean = double(draws) / n, sd = std::sqrt(draws * (1.0 / n) * (1 - 1.0 / n));
  for (int v = 0; v < n; ++v) EXPECT_LT(std::fabs(count[v] - mean), 5 * sd) << "value " << v;
  EXPECT_EQ(uniform_index(g, 1), 0u);
  // Just above 2^63 almost half of the outputs are rejected: still below n.
  const std::uint64_t big = (std::uint64_t{1} << 63) + 1;
  for (int k = 0; k < 100; ++k) EXPECT_LT(uniform_index(g, big), big);
}

TEST(Vacancies, CountIsTheRoundedFractionOfTheSites) {
  DemConfig c;
  c.box = {3, 3, 4};  // 72 sites
  c.box.vacancy_fraction = 0.1;
  EXPECT_EQ(vacancy_count(c.box), 7);  // 7.2
  c.box.vacancy_fraction = 0.5 / 72;
  EXPECT_EQ(vacancy_count(c.box), 1);  // half a site rounds up
  c.box.vacancy_fraction = 0;
  EXPECT_EQ(vacancy_count(c.box), 0);
}

TEST(Vacancies, PackingLeavesOutDrawnSitesKeepsTheLoadedOnesAndRepeats) {
  const char* toml = "[box]\nn = 3\nlayers = 4\nvacancy_fraction = 0.1\nvacancy_seed = 11\n";
  const DemConfig c = scene(toml);
  DemConfig full = c;
  full.box.vacancy_fraction = 0;
  const Particles p = fcc_packing(c), lattice = fcc_packing(full);
  ASSERT_EQ(p.size(), 72u - 7u);
  EXPECT_EQ(derive(c).particles, 65);
  EXPECT_EQ(derive(c).vacancies, 7);
  // Every particle on a lattice site, each site at most once.
  const auto all = positions(lattice);
  const std::set<Position> sites(all.begin(), all.end()), occupied = [&] {
    const auto v = positions(p);
    return std::set<Position>(v.begin(), v.end());
  }();
  EXPECT_EQ(occupied.size(), p.size());
  for (const auto& q : occupied) EXPECT_TRUE(sites.count(q));
  // The loaded particles sit where the full lattice's do, on the top layer.
  const auto loaded = loaded_particles(c.box, c.load.particles), loaded_full = loaded_particles(full.box, 2);
  ASSERT_EQ(loaded.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(p.x[loaded[k]], lattice.x[loaded_full[k]]);
    EXPECT_EQ(p.y[loaded[k]], lattice.y[loaded_full[k]]);
    EXPECT_EQ(p.z[loaded[k]], lattice.z[loaded_full[k]]);
    EXPECT_EQ(layer_from_top(c, loaded[k]), 1);
  }
  // The same scene gives the same packing; another seed other sites.
  EXPECT_EQ(positions(fcc_packing(scene(toml))), positions(p));
  DemConfig other = c;
  other.box.vacancy_seed = 12;
  EXPECT_NE(positions(fcc_packing(other)), positions(p));
}

// Over many seeds each site that may be emptied is emptied with the same
// probability (count / eligible sites), the loaded ones never.
TEST(Vacancies, EverySiteButTheLoadedIsEquallyLikelyToBeEmpty) {
  DemConfig c;
  c.box = {2, 2, 2};  // 16 sites
  c.box.vacancy_fraction = 2.0 / 16;
  c.load.particles = 2;
  DemConfig full = c;
  full.box.vacancy_fraction = 0;
  const auto all = positions(fcc_packing(full));
  const auto loaded_full = loaded_particles(full.box, 2);
  std::map<Position, int> emptied;
  const int seeds = 2000;
  for (int s = 0; s < seeds; ++s) {
    c.box.vacancy_seed = static_cast<std::uint64_t>(s);
    const auto v = positions(fcc_packing(c));
    const std::set<Position> occupied(v.begin(), v.end());
    ASSERT_EQ(occupied.size(), 14u);
    for (const auto& q : all) emptied[q] += occupied.count(q) ? 0 : 1;
  }
  for (long i : loaded_full) EXPECT_EQ(emptied[all[static_cast<std::size_t>(i)]], 0);
  const double prob = 2.0 / 14, mean = seeds * prob, sd = std::sqrt(seeds * prob * (1 - prob));
  int eligible = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (std::find(loaded_full.begin(), loaded_full.end(), static_cast<long>(i)) != loaded_full.end()) continue;
    ++eligible;
    EXPECT_LT(std::fabs(emptied[all[i]] - mean), 5 * sd) << "site " << i;
  }
  EXPECT_EQ(eligible, 14);
}

TEST(Vacancies, ResolvedSceneKeepsTheKeys) {
  const app::Scene s = app::parse_scene_string("[box]\nn = 3\nvacancy_fraction = 0.05\nvacancy_seed = 9\n", "<test>");
  const app::Scene r = app::parse_scene_string(app::resolved_scene_toml(s), "<resolved>");
  EXPECT_EQ(r.dem.box.vacancy_fraction, 0.05);
  EXPECT_EQ(r.dem.box.vacancy_seed, 9u);
}

// Without vacancies the seed draws nothing: two seeds make the same packing
// and hash as one scene (a study runs it once); with vacancies they are two.
TEST(Vacancies, TheSeedOfNoVacanciesIsNotAnotherScene) {
  const auto hash_and_packing = [](const std::string& box) {
    const app::Scene s = app::parse_scene_string("[box]\nn = 3\nlayers = 4\n" + box, "<test>");
    return std::pair{app::scene_hash(s), positions(fcc_packing(s.dem))};
  };
  const auto none1 = hash_and_packing("vacancy_seed = 1\n"), none2 = hash_and_packing("vacancy_seed = 2\n");
  EXPECT_EQ(none1.first, none2.first);
  EXPECT_EQ(none1.second, none2.second);
  const auto some1 = hash_and_packing("vacancy_fraction = 0.1\nvacancy_seed = 1\n"),
             some2 = hash_and_packing("vacancy_fraction = 0.1\nvacancy_seed = 2\n");
  EXPECT_NE(some1.first, some2.first);
  EXPECT_NE(some1.second, some2.second);
  EXPECT_NE(some1.first, none1.first);
}

}  // namespace
}  // namespace cvd::dem
