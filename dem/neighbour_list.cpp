#include "dem/neighbour_list.hpp"

#include <algorithm>
#include <cmath>

#include "dem/failure.hpp"

namespace cvd::dem {

namespace {

// Uniform cells no smaller than the largest cutoff over the particles'
// bounding box; particles sorted by cell with a counting sort.
struct CellGrid {
  double lo[3], inv;
  int n[3];
  std::vector<int> start, items;  // items of cell c: items[start[c] .. start[c+1])

  int coord(double v, int a) const {
    int c = static_cast<int>((v - lo[a]) * inv);
    return std::clamp(c, 0, n[a] - 1);
  }
  int cell(int cx, int cy, int cz) const { return (cz * n[1] + cy) * n[0] + cx; }
};

CellGrid make_grid(const Particles& p, double cell_size) {
  CellGrid g;
  const std::size_t np = p.size();
  const std::vector<double>* c[3] = {&p.x, &p.y, &p.z};
  g.inv = 1.0 / cell_size;
  for (int a = 0; a < 3; ++a) {
    const auto [mn, mx] = std::minmax_element(c[a]->begin(), c[a]->end());
    // A particle far outside any sensible box means the integration blew up.
    if (!std::isfinite(*mn) || !std::isfinite(*mx) || (*mx - *mn) * g.inv > 1e6)
      throw SimulationFailure(
          "a particle left the box by more than 1e6 cells: the integration blew up (time step "
          "too large or contacts too soft)");
    g.lo[a] = *mn;
    g.n[a] = std::max(1, static_cast<int>((*mx - *mn) * g.inv) + 1);
  }
  // A spread-out (exploding or very sparse) packing: coarser cells keep the
  // grid's size proportional to the particle count.
  while (static_cast<double>(g.n[0]) * g.n[1] * g.n[2] > 8.0 * static_cast<double>(np) + 64) {
    g.inv *= 0.5;
    for (int a = 0; a < 3; ++a) {
      const auto [mn, mx] = std::minmax_element(c[a]->begin(), c[a]->end());
      g.n[a] = std::max(1, static_cast<int>((*mx - *mn) * g.inv) + 1);
    }
  }
  const int cells = g.n[0] * g.n[1] * g.n[2];
  std::vector<int> of(np);
  g.start.assign(static_cast<std::size_t>(cells) + 1, 0);
  for (std::size_t i = 0; i < np; ++i) {
    of[i] = g.cell(g.coord(p.x[i], 0), g.coord(p.y[i], 1), g.coord(p.z[i], 2));
    ++g.start[static_cast<std::size_t>(of[i]) + 1];
  }
  for (int k = 0; k < cells; ++k) g.start[k + 1] += g.start[k];
  g.items.resize(np);
  std::vector<int> fill(g.start.begin(), g.start.end() - 1);
  for (std::size_t i = 0; i < np; ++i) g.items[fill[of[i]]++] = static_cast<int>(i);
  return g;
}

}  // namespace

void NeighbourList::build(const Particles& p, const std::array<WallPlane, wall_count>& walls) {
  const int np = static_cast<int>(p.size());
  const double rmax = np ? *std::max_element(p.radius.begin(), p.radius.end()) : 0.5;
  const CellGrid g = make_grid(p, 2 * rmax + skin_);

  // Neighbours of each i, found independently (so the parallel build is
  // deterministic), sorted ascending.
  std::vector<std::vector<int>> found(static_cast<std::size_t>(np));
#pragma omp parallel for schedule(static) num_threads(threads_)
  for (int i = 0; i < np; ++i) {
    auto& out = found[static_cast<std::size_t>(i)];
    const int cx = g.coord(p.x[i], 0), cy = g.coord(p.y[i], 1), cz = g.coord(p.z[i], 2);
    for (int z = std::max(cz - 1, 0); z <= std::min(cz + 1, g.n[2] - 1); ++z)
      for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, g.n[1] - 1); ++y)
        for (int x = std::max(cx - 1, 0); x <= std::min(cx + 1, g.n[0] - 1); ++x) {
          const int c = g.cell(x, y, z);
          for (int k = g.start[c]; k < g.start[c + 1]; ++k) {
            const int j = g.items[k];
            if (j <= i) continue;
            const double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j], dz = p.z[i] - p.z[j];
            const double cut = p.radius[i] + p.radius[j] + skin_;
            if (dx * dx + dy * dy + dz * dz < cut * cut) out.push_back(j);
          }
        }
    std::sort(out.begin(), out.end());
  }

  // New CSR list; the history of a pair already listed is carried over.
  PairList next;
  next.offset.assign(static_cast<std::size_t>(np) + 1, 0);
  for (int i = 0; i < np; ++i)
    next.offset[i + 1] = next.offset[i] + static_cast<int>(found[i].size());
  next.j.resize(static_cast<std::size_t>(next.offset[np]));
  next.shear.assign(3 * next.j.size(), 0.0);
  const bool carry = pairs_.offset.size() == next.offset.size();
#pragma omp parallel for schedule(static) num_threads(threads_)
  for (int i = 0; i < np; ++i) {
    int o = carry ? pairs_.offset[i] : 0;
    const int oe = carry ? pairs_.offset[i + 1] : 0;
    int e = next.offset[i];
    for (int j : found[i]) {
      next.j[e] = j;
      while (o < oe && pairs_.j[o] < j) ++o;
      if (o < oe && pairs_.j[o] == j)
        for (int c = 0; c < 3; ++c) next.shear[3 * e + c] = pairs_.shear[3 * o + c];
      ++e;
    }
  }
  pairs_ = std::move(next);

  // Walls: particles within R + skin of the plane. Histories live per
  // particle, so they need no carrying; a particle leaving the list had
  // lost contact (and so its history) while it was still listed.
  for (int w = 0; w < wall_count; ++w) {
    auto& wl = walls_[w];
    wl.shear.resize(3 * static_cast<std::size_t>(np), 0.0);
    wl.near.clear();
    const std::vector<double>& c = walls[w].axis == 0 ? p.x : walls[w].axis == 1 ? p.y : p.z;
    for (int i = 0; i < np; ++i)
      if (walls[w].sign * (c[i] - walls[w].position) < p.radius[i] + skin_) wl.near.push_back(i);
  }

  x0_ = p.x;
  y0_ = p.y;
  z0_ = p.z;
  ++builds_;
  update_wall_mask(p.size());
}

void NeighbourList::update_wall_mask(std::size_t n) {
  wall_mask_.assign(n, 0);
  for (int w = 0; w < wall_count; ++w)
    for (int i : walls_[w].near) wall_mask_[static_cast<std::size_t>(i)] |= 1u << w;
}

bool NeighbourList::needs_rebuild(const Particles& p) const {
  const int np = static_cast<int>(p.size());
  const double trigger = 0.25 * skin_ * skin_;
  int moved = 0;
#pragma omp parallel for schedule(static) num_threads(threads_) reduction(|| : moved)
  for (int i = 0; i < np; ++i) {
    const double dx = p.x[i] - x0_[i], dy = p.y[i] - y0_[i], dz = p.z[i] - z0_[i];
    // Also true for a non-finite position, which the build then reports.
    if (!(dx * dx + dy * dy + dz * dz <= trigger)) moved = 1;
  }
  return moved != 0;
}

}  // namespace cvd::dem
