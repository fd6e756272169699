#include "dem/cg/samples.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cvd::cg {
namespace {

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

}  // namespace

Vec3 Lattice::point(std::size_t index) const {
  const std::size_t n0 = static_cast<std::size_t>(n[0]), n1 = static_cast<std::size_t>(n[1]);
  const double i = static_cast<double>(index % n0), j = static_cast<double>((index / n0) % n1),
               k = static_cast<double>(index / (n0 * n1));
  return {origin[0] + i * axis[0][0] + j * axis[1][0] + k * axis[2][0],
          origin[1] + i * axis[0][1] + j * axis[1][1] + k * axis[2][1],
          origin[2] + i * axis[0][2] + j * axis[1][2] + k * axis[2][2]};
}

Lattice lattice_of(const Grid& g) {
  Lattice l;
  l.origin = g.origin;
  l.axis[0] = g.du;
  l.axis[1] = g.dv;
  // Degenerate directions (a single row) still need a length for the index
  // ranges; any orthogonal unit vector serves, as only index 0 is used.
  Vec3 normal = cross(g.du, g.dv);
  const double nn = std::sqrt(dot(normal, normal));
  if (nn > 0) normal = {normal[0] / nn, normal[1] / nn, normal[2] / nn};
  // Either sense serves; the one pointing up its largest coordinate keeps
  // axis-aligned planes axis-aligned with positive axes (for .vti output).
  int big = 0;
  for (int c = 1; c < 3; ++c)
    if (std::abs(normal[c]) > std::abs(normal[big])) big = c;
  if (normal[big] < 0) normal = {-normal[0], -normal[1], -normal[2]};
  l.axis[2] = normal;
  l.n = {g.nu, g.nv, 1};
  const double su = std::sqrt(dot(g.du, g.du)), sv = std::sqrt(dot(g.dv, g.dv));
  if (!(su > 0) || !(sv > 0) || std::abs(dot(g.du, g.dv)) > 1e-12 * su * sv)
    throw std::invalid_argument("grid '" + g.name + "': axes must be non-zero and orthogonal");
  return l;
}

Lattice box_lattice(const Vec3& lo, const Vec3& hi, double spacing) {
  Lattice l;
  l.origin = lo;
  for (int a = 0; a < 3; ++a) {
    const double len = hi[a] - lo[a];
    if (!(len >= 0) || !(spacing > 0)) throw std::invalid_argument("box lattice: need hi >= lo and spacing > 0");
    const int intervals = std::max(1, static_cast<int>(std::lround(len / spacing)));
    l.n[a] = len > 0 ? intervals + 1 : 1;
    l.axis[a] = {0, 0, 0};
    l.axis[a][a] = len > 0 ? len / intervals : spacing;
  }
  return l;
}

}  // namespace cvd::cg
