#pragma once
// The FCC packing of docs/model.md §2 (n lattice constants square, given
// layers) with a contact on all 12 neighbour pairs and wall contacts on the
// particles touching the base and the side walls; forces synthetic (the
// weight carried, plus noise), as the benchmark needs the DEM's contact
// count and geometry, not its numbers.
#include <cmath>
#include <random>
#include <vector>

#include "dem/snapshot.hpp"

namespace cvd::cg::bench {

inline dem::Snapshot synthetic_fcc(int n, int layers, unsigned seed, double noise = 0.1) {
  dem::Snapshot s;
  const double a = std::sqrt(2.0), half = 0.5 * a;
  const int m = 2 * n;  // lattice planes per side
  const double lx = (n - 0.5) * a + 1.0;
  std::vector<int> id(static_cast<std::size_t>(m) * m * layers, -1);
  auto at = [&](int i, int j, int k) -> int& { return id[static_cast<std::size_t>(i + m * (j + m * k))]; };
  for (int k = 0; k < layers; ++k)
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) {
        if ((i + j + k) % 2) continue;
        at(i, j, k) = static_cast<int>(s.size());
        s.position.push_back({-0.5 * lx + 0.5 + i * half, -0.5 * lx + 0.5 + j * half, 0.5 + k * half});
        s.velocity.push_back({0, 0, 0});
        s.omega.push_back({0, 0, 0});
        s.force.push_back({0, 0, 0});
        s.torque.push_back({0, 0, 0});
        s.radius.push_back(0.5);
        s.mass.push_back(1.0);
      }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int off[6][3] = {{1, 1, 0}, {1, -1, 0}, {1, 0, 1}, {1, 0, -1}, {0, 1, 1}, {0, 1, -1}};
  for (int k = 0; k < layers; ++k)
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) {
        const int p = at(i, j, k);
        if (p < 0) continue;
        const double carried = 1.0 + 0.25 * (layers - 1 - k);
        for (const auto& o : off) {
          const int i2 = i + o[0], j2 = j + o[1], k2 = k + o[2];
          if (i2 < 0 || j2 < 0 || k2 < 0 || i2 >= m || j2 >= m || k2 >= layers) continue;
          const int q = at(i2, j2, k2);
          dem::PairContact c;
          c.i = p;
          c.j = q;
          for (int d = 0; d < 3; ++d) c.branch[d] = s.position[p][d] - s.position[q][d];
          const double fn = carried * (1 + noise * u(rng));
          for (int d = 0; d < 3; ++d) c.force[d] = fn * c.branch[d] + 0.05 * noise * u(rng);
          for (int d = 0; d < 3; ++d) c.point[d] = s.position[q][d] + 0.5 * c.branch[d];
          s.contacts.push_back(c);
        }
        auto wall = [&](int w, int axis, double plane) {
          dem::WallContact c;
          c.i = p;
          c.wall = w;
          c.point = s.position[p];
          c.point[axis] = plane;
          for (int d = 0; d < 3; ++d) c.branch[d] = s.position[p][d] - c.point[d];
          c.force = {0, 0, 0};
          c.force[axis] = (plane < 0 || axis == 2 ? 1.0 : -1.0) * carried * (1 + noise * u(rng));
          s.wall_contacts.push_back(c);
        };
        if (k == 0) wall(0, 2, 0.0);
        if (i == 0) wall(1, 0, -0.5 * lx);
        if (i == m - 1) wall(2, 0, 0.5 * lx);
        if (j == 0) wall(3, 1, -0.5 * lx);
        if (j == m - 1) wall(4, 1, 0.5 * lx);
      }
  return s;
}

}  // namespace cvd::cg::bench
