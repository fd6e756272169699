#include "dem/packing.hpp"

#include <algorithm>
#include <numeric>
#include <tuple>

#include "dem/derived.hpp"

namespace cvd::dem {

std::array<WallPlane, wall_count> box_walls(const DemConfig& c) {
  const double hx = 0.5 * box_side(c.box.nx, c.particle);
  const double hy = 0.5 * box_side(c.box.ny, c.particle);
  return {WallPlane{2, 0.0, +1}, WallPlane{0, -hx, +1}, WallPlane{0, hx, -1},
          WallPlane{1, -hy, +1}, WallPlane{1, hy, -1}};
}

namespace {
// Site (i, j, layer) with 0 <= i < 2 nx, 0 <= j < 2 ny; occupied when
// i + j + layer is even.
struct Site {
  int i, j, layer;
};
// Sites per strip along y (about): see sites().
constexpr int strip_sites = 20;
// Index order: strips of about strip_sites rows along y, and in each strip
// layer by layer from the base, then j, then i (i fastest). A particle's
// neighbours then lie within one strip-layer of its index (rather than one
// whole layer): the force loop finds them in cache on the large boxes. A
// box up to 10 lattice constants deep is a single strip (layer, j, i).
std::vector<Site> sites(const BoxParameters& b) {
  std::vector<Site> s;
  s.reserve(static_cast<std::size_t>(particle_count(b)));
  const int rows = 2 * b.ny;
  const int strips = std::max(1, (rows + strip_sites - 1) / strip_sites);
  for (int st = 0; st < strips; ++st) {
    const int j0 = rows * st / strips, j1 = rows * (st + 1) / strips;
    for (int k = 0; k < b.layers; ++k)
      for (int j = j0; j < j1; ++j)
        for (int i = 0; i < 2 * b.nx; ++i)
          if ((i + j + k) % 2 == 0) s.push_back({i, j, k});
  }
  return s;
}
}  // namespace

Particles fcc_packing(const DemConfig& c) {
  const auto& b = c.box;
  const double d = c.particle.diameter, R = 0.5 * d;
  const double half_a = 0.5 * lattice_constant(c.particle);
  const double x0 = -0.5 * box_side(b.nx, c.particle) + R;
  const double y0 = -0.5 * box_side(b.ny, c.particle) + R;
  const auto s = sites(b);
  Particles p;
  p.resize(s.size());
  for (std::size_t n = 0; n < s.size(); ++n) {
    p.x[n] = x0 + s[n].i * half_a;
    p.y[n] = y0 + s[n].j * half_a;
    p.z[n] = R + s[n].layer * half_a;
    p.radius[n] = R;
    p.mass[n] = c.particle.mass;
  }
  return p;
}

int layer_from_top(const BoxParameters& b, long index) {
  return b.layers - sites(b)[static_cast<std::size_t>(index)].layer;
}

std::vector<long> loaded_particles(const BoxParameters& b, int count) {
  const auto s = sites(b);
  std::vector<long> idx;
  for (std::size_t n = 0; n < s.size(); ++n)
    if (s[n].layer == b.layers - 1) idx.push_back(static_cast<long>(n));
  // Twice the distance from the axis in units of a/2 along each axis; ties
  // go to the smaller (j, i), whatever the index order.
  auto key = [&](long n) {
    const auto& q = s[static_cast<std::size_t>(n)];
    const long ex = 2L * q.i - (2L * b.nx - 1), ey = 2L * q.j - (2L * b.ny - 1);
    return std::make_tuple(ex * ex + ey * ey, q.j, q.i);
  };
  std::sort(idx.begin(), idx.end(), [&](long u, long v) { return key(u) < key(v); });
  idx.resize(static_cast<std::size_t>(std::min<long>(count, static_cast<long>(idx.size()))));
  std::sort(idx.begin(), idx.end());
  return idx;
}

long first_particle_off_its_site(const Particles& sites, const Particles& state, double diameter) {
  if (sites.size() != state.size()) return static_cast<long>(std::min(sites.size(), state.size()));
  const double limit2 = 0.25 * diameter * diameter;
  for (std::size_t i = 0; i < sites.size(); ++i) {
    const double dx = state.x[i] - sites.x[i], dy = state.y[i] - sites.y[i], dz = state.z[i] - sites.z[i];
    if (!(dx * dx + dy * dy + dz * dz <= limit2)) return static_cast<long>(i);
  }
  return -1;
}

}  // namespace cvd::dem
