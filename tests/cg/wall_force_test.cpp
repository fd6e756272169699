// Wall force density maps: their integrals over the wall equal the total
// force the wall carries (docs/model.md §6), binned exactly and smoothed to the
// accuracy of the trapezoidal rule on the 0.1 d grid (the truncated kernel
// jumps by about 1e-4 of its peak at the cutoff circle, which the rule
// resolves only to O(h): a few 1e-5 relative); the response is final - initial.
#include <gtest/gtest.h>

#include <iostream>
#include <random>

#include "dem/cg/wall_force.hpp"
#include "tests/cg/synthetic.hpp"

namespace cvd::cg {
namespace {

Vec3 integral(const WallMap& m, const std::vector<Vec3>& field) {
  Vec3 s{};
  for (std::size_t k = 0; k < field.size(); ++k)
    for (int a = 0; a < 3; ++a) s[a] += field[k][a] * m.cell_area[k];
  return s;
}

TEST(BaseForce, IntegralEqualsTotalBaseForce) {
  const int nx = 9, ny = 9, layers = 10;
  const double load = 4.0;
  const dem::Snapshot s = test::column_array(nx, ny, layers, load);
  const double expected = nx * ny * layers + load;  // statics: weight plus load
  const Grid base = horizontal_plane("base", 0, nx, ny, 0.1);
  const WallMap m = wall_force_map(s, 0, base, 1.0, 3.0);
  EXPECT_NEAR(m.total[2], expected, 1e-12 * expected);
  const Vec3 b = integral(m, m.binned), g = integral(m, m.smoothed);
  std::cout << "[ measured ] base force: binned " << b[2] << " smoothed " << g[2] << " expected " << expected
            << "\n";
  EXPECT_NEAR(b[2], expected, 1e-12 * expected);
  EXPECT_NEAR(g[2], expected, 5e-5 * expected);
  EXPECT_NEAR(g[0], 0.0, 1e-12 * expected);
  // The loaded column shows in the smoothed map above the others.
  const std::size_t centre = static_cast<std::size_t>(base.nu / 2 + base.nu * (base.nv / 2));
  EXPECT_GT(m.smoothed[centre][2], m.smoothed[base.nu + 1][2]);
}

TEST(SideWallForce, RandomContactsAnywhereOnTheWall) {
  // Contacts scattered over the wall x = -L/2, including the corners.
  dem::Snapshot s;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double L = 10.19, H = 9.69;
  Vec3 total{};
  for (int c = 0; c < 200; ++c) {
    test::add_particle(s, {-0.5 * L + 0.5, 0, 0});
    dem::WallContact w;
    w.i = c;
    w.wall = 1;
    w.point = {-0.5 * L, L * (u(rng) - 0.5), H * u(rng)};
    if (c < 4) w.point = {-0.5 * L, (c % 2 ? 0.5 : -0.5) * L, c < 2 ? 0.0 : H};  // corners
    w.force = {1 + u(rng), 0.2 * (u(rng) - 0.5), 0.1};
    w.branch = {0.5, 0, 0};
    for (int a = 0; a < 3; ++a) total[a] += w.force[a];
    s.wall_contacts.push_back(w);
  }
  const Grid side = plane_at_x("side_xlo", -0.5 * L, L, H, 0.1);
  const WallMap m = wall_force_map(s, 1, side, 1.0, 3.0);
  const Vec3 b = integral(m, m.binned), g = integral(m, m.smoothed);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(b[a], total[a], 1e-12 * std::abs(total[0]));
    EXPECT_NEAR(g[a], total[a], 5e-5 * std::abs(total[0]));
  }
  // Contacts of other walls are not counted.
  const WallMap other = wall_force_map(s, 2, plane_at_x("side_xhi", 0.5 * L, L, H, 0.1), 1.0, 3.0);
  EXPECT_EQ(other.total[0], 0.0);
}

TEST(WallForce, ResponseIsFinalMinusInitial) {
  const dem::Snapshot a = test::column_array(5, 5, 6, 0.0), b = test::column_array(5, 5, 6, 2.5);
  const Grid base = horizontal_plane("base", 0, 5, 5, 0.1);
  const WallMap r = response(wall_force_map(b, 0, base, 1.0, 3.0), wall_force_map(a, 0, base, 1.0, 3.0));
  EXPECT_NEAR(r.total[2], 2.5, 1e-12);
  EXPECT_NEAR(integral(r, r.binned)[2], 2.5, 1e-12);
  EXPECT_NEAR(integral(r, r.smoothed)[2], 2.5, 5e-5 * 2.5);
}

}  // namespace
}  // namespace cvd::cg
