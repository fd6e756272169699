#include "dem/packing.hpp"

#include <algorithm>
#include <numeric>
#include <tuple>

#include "dem/derived.hpp"
#include "dem/size_dispersity.hpp"
#include "dem/vacancies.hpp"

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

// The ordering key of loaded_particles: twice the distance from the axis in
// units of a/2 along each axis; ties go to the smaller (j, i), whatever the
// index order.
std::tuple<long, int, int> axis_key(const BoxParameters& b, const Site& q) {
  const long ex = 2L * q.i - (2L * b.nx - 1), ey = 2L * q.j - (2L * b.ny - 1);
  return std::make_tuple(ex * ex + ey * ey, q.j, q.i);
}

// The `count` top-layer sites nearest the axis, in any order.
std::vector<Site> nearest_top_sites(const BoxParameters& b, int count) {
  std::vector<Site> top;
  const int k = b.layers - 1;
  for (int j = 0; j < 2 * b.ny; ++j)
    for (int i = 0; i < 2 * b.nx; ++i)
      if ((i + j + k) % 2 == 0) top.push_back({i, j, k});
  std::sort(top.begin(), top.end(), [&](const Site& u, const Site& v) { return axis_key(b, u) < axis_key(b, v); });
  top.resize(static_cast<std::size_t>(std::clamp<long>(count, 0, static_cast<long>(top.size()))));
  return top;
}

// The site's number in the canonical order of dem/vacancies.hpp (layer,
// then j, then i; each row holds nx sites).
std::size_t canonical_number(const BoxParameters& b, const Site& q) {
  return static_cast<std::size_t>(q.layer) * 2 * b.nx * b.ny + static_cast<std::size_t>(q.j) * b.nx +
         static_cast<std::size_t>(q.i / 2);
}

// Which sites are vacant (canonical numbers), the `loaded` top sites nearest
// the axis kept; empty when the box has no vacancies.
std::vector<bool> vacant_sites(const BoxParameters& b, int loaded) {
  const long count = vacancy_count(b);
  if (count <= 0) return {};
  std::vector<std::size_t> kept;
  for (const Site& q : nearest_top_sites(b, loaded)) kept.push_back(canonical_number(b, q));
  return draw_vacancies(static_cast<std::size_t>(particle_count(b)), kept, count, b.vacancy_seed);
}

// Index order: strips of about strip_sites rows along y, and in each strip
// layer by layer from the base, then j, then i (i fastest). A particle's
// neighbours then lie within one strip-layer of its index (rather than one
// whole layer): the force loop finds them in cache on the large boxes. A
// box up to 10 lattice constants deep is a single strip (layer, j, i).
// Vacant sites (dem/vacancies.hpp, the `loaded` sites kept) are left out.
std::vector<Site> sites(const BoxParameters& b, int loaded) {
  const std::vector<bool> vacant = vacant_sites(b, loaded);
  std::vector<Site> s;
  s.reserve(static_cast<std::size_t>(particle_count(b)));
  const int rows = 2 * b.ny;
  const int strips = std::max(1, (rows + strip_sites - 1) / strip_sites);
  for (int st = 0; st < strips; ++st) {
    const int j0 = rows * st / strips, j1 = rows * (st + 1) / strips;
    for (int k = 0; k < b.layers; ++k)
      for (int j = j0; j < j1; ++j)
        for (int i = 0; i < 2 * b.nx; ++i)
          if ((i + j + k) % 2 == 0 && (vacant.empty() || !vacant[canonical_number(b, {i, j, k})]))
            s.push_back({i, j, k});
  }
  return s;
}
}  // namespace

Particles fcc_packing(const DemConfig& c) {
  const auto& b = c.box;
  // The sites are s apart (s = d for equal spheres, the largest drawn-able
  // diameter otherwise: docs/model.md §2), so no sphere overlaps another or
  // a wall at the start.
  const double R = 0.5 * site_diameter(c.particle);
  const double half_a = 0.5 * lattice_constant(c.particle);
  const double x0 = -0.5 * box_side(b.nx, c.particle) + R;
  const double y0 = -0.5 * box_side(b.ny, c.particle) + R;
  const auto s = sites(b, c.load.particles);
  const bool spread = c.particle.size.spread > 0;
  const std::vector<double> ratio =
      spread ? draw_diameter_ratios(static_cast<std::size_t>(particle_count(b)), c.particle.size)
             : std::vector<double>{};
  Particles p;
  p.resize(s.size());
  for (std::size_t n = 0; n < s.size(); ++n) {
    p.x[n] = x0 + s[n].i * half_a;
    p.y[n] = y0 + s[n].j * half_a;
    p.z[n] = R + s[n].layer * half_a;
    if (spread) {
      const double d = c.particle.diameter * ratio[canonical_number(b, s[n])];
      p.radius[n] = 0.5 * d;
      p.mass[n] = mass_of_diameter(c.particle, d);
    } else {
      p.radius[n] = R;
      p.mass[n] = c.particle.mass;
    }
  }
  return p;
}

int layer_from_top(const DemConfig& c, long index) {
  return c.box.layers - sites(c.box, c.load.particles)[static_cast<std::size_t>(index)].layer;
}

std::vector<long> loaded_particles(const BoxParameters& b, int count) {
  const auto s = sites(b, count);
  std::vector<long> idx;
  for (std::size_t n = 0; n < s.size(); ++n)
    if (s[n].layer == b.layers - 1) idx.push_back(static_cast<long>(n));
  auto key = [&](long n) { return axis_key(b, s[static_cast<std::size_t>(n)]); };
  std::sort(idx.begin(), idx.end(), [&](long u, long v) { return key(u) < key(v); });
  idx.resize(static_cast<std::size_t>(std::min<long>(count, static_cast<long>(idx.size()))));
  std::sort(idx.begin(), idx.end());
  return idx;
}

long first_particle_off_its_site(const Particles& sites, const Particles& state, double diameter) {
  if (sites.size() != state.size()) return static_cast<long>(std::min(sites.size(), state.size()));
  // Spread sizes: the spheres fall into the gaps of the expanded lattice,
  // farther than d/2 from their sites, but each keeps the radius drawn for
  // its site, which then tells the numbering.
  const bool spread = std::any_of(sites.radius.begin(), sites.radius.end(),
                                  [&](double r) { return r != sites.radius.front(); });
  if (spread) {
    for (std::size_t i = 0; i < sites.size(); ++i)
      if (state.radius[i] != sites.radius[i]) return static_cast<long>(i);
    return -1;
  }
  const double limit2 = 0.25 * diameter * diameter;
  for (std::size_t i = 0; i < sites.size(); ++i) {
    const double dx = state.x[i] - sites.x[i], dy = state.y[i] - sites.y[i], dz = state.z[i] - sites.z[i];
    if (!(dx * dx + dy * dy + dz * dz <= limit2)) return static_cast<long>(i);
  }
  return -1;
}

}  // namespace cvd::dem
