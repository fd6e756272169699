#include "dem/static/near_contacts.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <unordered_set>

#include "dem/packing.hpp"

namespace cvd::dem {
namespace {

long long pair_key(long i, long j) { return static_cast<long long>(std::min(i, j)) << 32 | std::max(i, j); }

}  // namespace

NearContacts near_contacts(const Snapshot& s, const DemConfig& config, double max_gap) {
  NearContacts out;
  const long n = static_cast<long>(s.size());
  if (n == 0) return out;
  std::unordered_set<long long> touching;
  for (const auto& c : s.contacts) touching.insert(pair_key(c.i, c.j));
  std::unordered_set<long long> touching_wall;
  for (const auto& c : s.wall_contacts) touching_wall.insert(pair_key(c.i, n + c.wall));

  // Cell list: cells no smaller than the largest reach 2 R_max + max_gap,
  // so every candidate of a particle lies in its own or the 26 cells around.
  const double r_max = *std::max_element(s.radius.begin(), s.radius.end());
  const double cell = 2 * r_max + max_gap;
  Vec3 lo = s.position[0];
  for (const auto& x : s.position)
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], x[a]);
  const auto cell_of = [&](const Vec3& x, int a) { return static_cast<long>(std::floor((x[a] - lo[a]) / cell)); };
  const auto key = [](long cx, long cy, long cz) { return (cx * 1000003 + cy) * 1000003 + cz; };
  std::unordered_map<long, std::vector<long>> cells;
  for (long p = 0; p < n; ++p)
    cells[key(cell_of(s.position[p], 0), cell_of(s.position[p], 1), cell_of(s.position[p], 2))].push_back(p);

  for (long p = 0; p < n; ++p) {
    const long cx = cell_of(s.position[p], 0), cy = cell_of(s.position[p], 1), cz = cell_of(s.position[p], 2);
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dz = -1; dz <= 1; ++dz) {
          const auto it = cells.find(key(cx + dx, cy + dy, cz + dz));
          if (it == cells.end()) continue;
          for (long q : it->second) {
            if (q <= p) continue;
            double d2 = 0;
            for (int a = 0; a < 3; ++a) d2 += std::pow(s.position[p][a] - s.position[q][a], 2);
            const double gap = std::sqrt(d2) - (s.radius[p] + s.radius[q]);
            if (gap > 0 && gap <= max_gap && !touching.count(pair_key(p, q))) out.pairs.push_back({p, q, gap});
          }
        }
  }

  // Walls: the plane distance of each centre (docs/model.md §3, fix wall/gran).
  const auto planes = box_walls(config);
  for (int w = 0; w < wall_count; ++w)
    for (long p = 0; p < n; ++p) {
      const double coordinate = s.position[p][planes[w].axis];
      const double distance = planes[w].sign * (coordinate - planes[w].position);
      const double gap = distance - s.radius[p];
      if (gap <= 0 || gap > max_gap || touching_wall.count(pair_key(p, n + w))) continue;
      NearWall c{p, w, gap, {0, 0, 0}};
      c.branch[planes[w].axis] = planes[w].sign * distance;
      out.walls.push_back(c);
    }
  return out;
}

}  // namespace cvd::dem
