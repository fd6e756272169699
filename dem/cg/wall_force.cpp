#include "dem/cg/wall_force.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "dem/cg/gaussian_kernel.hpp"
#include "dem/cg/samples.hpp"
#include "dem/cg/scatter.hpp"

namespace cvd::cg {
namespace {

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

struct PlaneSource {
  Vec3 start{}, end{};
  Vec3 values{};
};

// Width of node i's cell along an axis of n nodes spaced h: [i-1/2, i+1/2] h
// clipped to [0, (n-1) h].
double cell_width(int i, int n, double h) {
  if (n == 1) return 1.0;
  return (i == 0 || i == n - 1) ? 0.5 * h : h;
}

}  // namespace

Vec3 inward_normal(int wall) {
  switch (wall) {
    case 0: return {0, 0, 1};
    case 1: return {1, 0, 0};
    case 2: return {-1, 0, 0};
    case 3: return {0, 1, 0};
    case 4: return {0, -1, 0};
    default: throw std::invalid_argument("inward_normal: no wall " + std::to_string(wall));
  }
}

WallMap wall_force_map(const dem::Snapshot& s, int wall, const Grid& plane, double omega, double cutoff,
                       int threads) {
  WallMap m;
  m.grid = plane;
  m.wall = wall;
  const std::size_t n = plane.size();
  m.binned.assign(n, Vec3{});
  m.smoothed.assign(n, Vec3{});
  m.cell_area.resize(n);
  const double hu = std::sqrt(dot(plane.du, plane.du)), hv = std::sqrt(dot(plane.dv, plane.dv));
  const Vec3 eu{plane.du[0] / hu, plane.du[1] / hu, plane.du[2] / hu};
  const Vec3 ev{plane.dv[0] / hv, plane.dv[1] / hv, plane.dv[2] / hv};
  for (int j = 0; j < plane.nv; ++j)
    for (int i = 0; i < plane.nu; ++i)
      m.cell_area[static_cast<std::size_t>(i + plane.nu * j)] =
          cell_width(i, plane.nu, hu) * cell_width(j, plane.nv, hv);
  const double U = (plane.nu - 1) * hu, V = (plane.nv - 1) * hv;

  // Binned, and the in-plane sources with their mirror images.
  std::vector<PlaneSource> sources;
  const double radius = cutoff * omega;
  for (const auto& c : s.wall_contacts) {
    if (c.wall != wall) continue;
    for (int a = 0; a < 3; ++a) m.total[a] += c.force[a];
    const Vec3 d{c.point[0] - plane.origin[0], c.point[1] - plane.origin[1], c.point[2] - plane.origin[2]};
    const double u = std::clamp(dot(d, eu), 0.0, U), v = std::clamp(dot(d, ev), 0.0, V);
    const int i = plane.nu > 1 ? static_cast<int>(std::lround(u / hu)) : 0;
    const int j = plane.nv > 1 ? static_cast<int>(std::lround(v / hv)) : 0;
    const std::size_t k = static_cast<std::size_t>(i + plane.nu * j);
    for (int a = 0; a < 3; ++a) m.binned[k][a] += c.force[a] / m.cell_area[k];
    for (double ui : {u, -u, 2 * U - u}) {
      if (ui != u && std::abs(ui - u) >= 2 * radius) continue;  // image out of reach
      for (double vi : {v, -v, 2 * V - v}) {
        if (vi != v && std::abs(vi - v) >= 2 * radius) continue;
        PlaneSource p;
        for (int a = 0; a < 3; ++a) p.start[a] = plane.origin[a] + ui * eu[a] + vi * ev[a];
        p.end = p.start;
        p.values = c.force;
        sources.push_back(p);
      }
    }
  }
  // phi_2 truncated at the same radius and renormalised by its mass inside it.
  const double inv_w2 = 1.0 / (omega * omega);
  const double norm = gaussian::norm_2d(omega, cutoff);
  const double r2max = radius * radius;
  std::vector<double> out(3 * n, 0.0);
  detail::scatter<3>(
      Samples::of(lattice_of(plane)), sources, radius,
      detail::per_point([&](const PlaneSource&, const Vec3& p) {
        const double r2 = dot(p, p);
        return r2 < r2max ? norm * std::exp(-r2 * inv_w2) : 0.0;
      }),
      out, threads);
  for (std::size_t k = 0; k < n; ++k) m.smoothed[k] = {out[3 * k], out[3 * k + 1], out[3 * k + 2]};
  return m;
}

WallMap response(const WallMap& fin, const WallMap& ini) {
  if (fin.binned.size() != ini.binned.size() || fin.wall != ini.wall)
    throw std::invalid_argument("wall map response: maps of different walls or grids");
  WallMap r = fin;
  for (std::size_t k = 0; k < r.binned.size(); ++k)
    for (int a = 0; a < 3; ++a) {
      r.binned[k][a] -= ini.binned[k][a];
      r.smoothed[k][a] -= ini.smoothed[k][a];
    }
  for (int a = 0; a < 3; ++a) r.total[a] -= ini.total[a];
  return r;
}

}  // namespace cvd::cg
