// What fraction of a side wall's force per area the coarse-grained side-wall
// map's mean normal stress shows (cmp2-s3.md, item 1). Rows of touching unit
// spheres along x between the walls x = -/+ nx/2, at y = j - (ny-1)/2 and
// z = 0.5 + k, each row pressed by its own force P_k (the wall contacts carry
// it too): sigma_xx = P_k along the row and the wall's load is the sum of P_k.
//
// Independent number: at a point on the wall x = -nx/2 a row at distance R
// contributes P_k times the kernel's line integral over the half line from
// the wall, exp(-R^2/w^2) erf(sqrt(c^2 w^2 - R^2)/w) / (2 pi w^2 M),
// M = erf(c) - (2/sqrt pi) c exp(-c^2) (kernel.hpp's truncated Gaussian):
// half the kernel lies outside the box, and the map's edges (base, top row
// centres, the side walls) cut more.
//  - uniform compression: the map's mean is 0.431 of the force per area
//    (1/2 times 0.862 from the edges: the top row's centres are the map's top
//    edge, its bottom row 0.5 d above the base);
//  - a signed pattern like the DEM demo's (compression at mid height,
//    tension in the top rows, the largest on the map's top edge) gives 0.14:
//    the ratio of two means of a nearly cancelling load, not a missing share
//    of the stress (the demo itself: 0.215).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "dem/cg/coarse_grain.hpp"
#include "dem/cg/grid.hpp"
#include "dem/snapshot.hpp"
#include "tests/cg/synthetic.hpp"

namespace {
using cvd::cg::test::add_particle;
using cvd::Vec3;

struct Rows {
  cvd::dem::Snapshot snap;
  double x_wall = 0, ly = 0, z_top = 0;
};

// Rows of nx spheres; row (j, k) carries the compressive force p[k].
Rows pressed_rows(int nx, int ny, const std::vector<double>& p) {
  Rows r;
  r.x_wall = -0.5 * nx;
  r.ly = ny;
  r.z_top = 0.5 + static_cast<double>(p.size() - 1);
  for (std::size_t k = 0; k < p.size(); ++k)
    for (int j = 0; j < ny; ++j) {
      const double y = j - 0.5 * (ny - 1), z = 0.5 + static_cast<double>(k);
      const int first = static_cast<int>(r.snap.size());
      for (int i = 0; i < nx; ++i) add_particle(r.snap, {r.x_wall + 0.5 + i, y, z});
      for (int i = 1; i < nx; ++i) {
        cvd::dem::PairContact c;  // particle first+i pushed by first+i-1: force on i along +x
        c.i = first + i;
        c.j = first + i - 1;
        c.force = {p[k], 0, 0};
        c.branch = {1, 0, 0};
        c.point = {r.x_wall + i, y, z};
        r.snap.contacts.push_back(c);
      }
      cvd::dem::WallContact lo, hi;
      lo.i = first, lo.wall = 1, lo.force = {p[k], 0, 0}, lo.branch = {0.5, 0, 0}, lo.point = {r.x_wall, y, z};
      hi.i = first + nx - 1, hi.wall = 2, hi.force = {-p[k], 0, 0}, hi.branch = {-0.5, 0, 0},
      hi.point = {-r.x_wall, y, z};
      r.snap.wall_contacts.push_back(lo);
      r.snap.wall_contacts.push_back(hi);
    }
  return r;
}

struct Fraction {
  double cg_mean = 0, closed_form_mean = 0, load_per_area = 0;
};

Fraction side_map_fraction(const Rows& r, int ny, const std::vector<double>& p, double w, double c) {
  const cvd::cg::Grid g = cvd::cg::plane_at_x("side_xlo", r.x_wall, r.ly, r.z_top, 0.1);
  const auto pts = g.points();
  cvd::cg::CgOptions opt;
  opt.omega = w;
  opt.cutoff = c;
  opt.threads = 1;
  const cvd::cg::Fields f = cvd::cg::coarse_grain(r.snap, cvd::cg::Samples::of(pts), opt);
  const double m = std::erf(c) - 2.0 / std::sqrt(M_PI) * c * std::exp(-c * c);
  Fraction out;
  for (std::size_t n = 0; n < pts.size(); ++n) {
    out.cg_mean += f.stress(n)[0];
    double s = 0;
    for (std::size_t k = 0; k < p.size(); ++k)
      for (int j = 0; j < ny; ++j) {
        const double dy = pts[n][1] - (j - 0.5 * (ny - 1)), dz = pts[n][2] - (0.5 + static_cast<double>(k));
        const double r2 = dy * dy + dz * dz;
        if (r2 >= c * c * w * w) continue;
        s += p[k] * std::exp(-r2 / (w * w)) * std::erf(std::sqrt(c * c * w * w - r2) / w) / (2 * M_PI * w * w * m);
      }
    out.closed_form_mean += s;
  }
  out.cg_mean /= static_cast<double>(pts.size());
  out.closed_form_mean /= static_cast<double>(pts.size());
  double load = 0;
  for (double pk : p) load += pk * ny;
  out.load_per_area = load / (r.ly * r.z_top);  // the map's area: base to the top row centres
  return out;
}

TEST(SideWallMap, UniformCompressionShowsHalfTheWallForceLessTheEdges) {
  const int nx = 12, ny = 10;
  const std::vector<double> p(10, 1.0);
  const Rows r = pressed_rows(nx, ny, p);
  const Fraction f = side_map_fraction(r, ny, p, 1.0, 3.0);
  EXPECT_NEAR(f.cg_mean, f.closed_form_mean, 1e-10 * std::abs(f.closed_form_mean));
  const double fraction = f.cg_mean / f.load_per_area;
  EXPECT_NEAR(fraction, 0.4310, 5e-4);  // measured 0.43097
  EXPECT_LT(fraction, 0.5);
}

// The demo's pattern (per 0.5 d height bins of the exact load its contacts
// carry across x = wall + 0.25, response, scaled): compression over the lower
// two thirds, tension in the top three rows.
TEST(SideWallMap, SignedLoadWithTensionAtTheTopEdgeShowsFarLess) {
  const int nx = 12, ny = 10;
  const std::vector<double> p = {0.1, 0.6, 0.6, 0.6, 0.6, 0.6, 0.5, -0.6, -1.9, -3.8};
  const Rows r = pressed_rows(nx, ny, p);
  const Fraction f = side_map_fraction(r, ny, p, 1.0, 3.0);
  EXPECT_NEAR(f.cg_mean, f.closed_form_mean, 1e-10 * std::abs(f.closed_form_mean));
  const double fraction = f.cg_mean / f.load_per_area;
  EXPECT_NEAR(fraction, 0.1395, 5e-4);  // measured 0.13950
  EXPECT_LT(f.cg_mean, 0.0);  // the same sign as the wall's load
}

}  // namespace
