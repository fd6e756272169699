#pragma once
// Which points of a grid row can see a contact: the part of the line
// q + t a (t real) inside the capsule of radius c about the segment from 0
// to e, i.e. the points within c of the segment, where the line term of
// docs/model.md §6 is nonzero (the kernel is truncated at c). The capsule
// is convex, so this is one interval: the hull of the line's intervals in
// the sphere about each end and in the cylinder between the end planes.
//
// The capsule is widened by a relative 1e-9 of c^2, so that rounding never
// drops a point inside it (a point just outside gets weight 0 from the line
// term itself).
#include <algorithm>
#include <cmath>

#include "common/vec3.hpp"

namespace cvd::cg {

namespace detail {
inline double dot(const Vec3& x, const Vec3& y) { return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]; }
}  // namespace detail

// t with A t^2 + 2 B t + C <= 0 (A >= 0, inv_A = 1/A or 0 where A = 0),
// intersected into [lo, hi]; false where empty. Roots as (-B -+ sqrt) / A
// with the reciprocal: one root loses about eps |B| / A to cancellation,
// far below the capsule's widening (this runs once per grid row).
inline bool quadratic_interval(double A, double inv_A, double B, double C, double& lo, double& hi) {
  if (A > 0) {
    const double disc = B * B - A * C;
    if (!(disc >= 0)) return false;
    const double root = std::sqrt(disc);
    lo = std::max(lo, (-B - root) * inv_A);
    hi = std::min(hi, (-B + root) * inv_A);
  } else if (B != 0) {
    const double r = -C / (2 * B);
    if (B > 0) hi = std::min(hi, r);
    else lo = std::max(lo, r);
  } else if (C > 0) {
    return false;
  }
  return lo <= hi;
}

// Precomputed per segment e and row direction a (the grid's row axis).
struct CapsuleRows {
  CapsuleRows(const Vec3& axis, const Vec3& segment, double c)
      : a(axis), e(segment), aa(detail::dot(axis, axis)), ae(detail::dot(axis, segment)),
        ee(detail::dot(segment, segment)), inv_ee(ee > 0 ? 1.0 / ee : 0.0),
        a_perp2(std::max(0.0, aa - ae * ae * inv_ee)), inv_aa(aa > 0 ? 1.0 / aa : 0.0),
        inv_a_perp2(a_perp2 > 0 ? 1.0 / a_perp2 : 0.0), inv_ae(ae != 0 ? 1.0 / ae : 0.0), c2(c * c * (1 + 1e-9)) {}

  // The interval [lo, hi] of t for the row q + t a (q relative to the
  // segment's start), intersected into the given [lo, hi]; false where
  // the row misses the capsule. A zero segment is the sphere about its start.
  bool clip(const Vec3& q, double& lo, double& hi) const {
    const double qa = detail::dot(q, a), qq = detail::dot(q, q), qe = detail::dot(q, e);
    bool any = false;
    double lo_hull = hi, hi_hull = lo;
    auto take = [&](double A, double inv_A, double B, double C, double l, double h) {
      if (!quadratic_interval(A, inv_A, B, C, l, h)) return;
      any = true;
      lo_hull = std::min(lo_hull, l);
      hi_hull = std::max(hi_hull, h);
    };
    take(aa, inv_aa, qa, qq - c2, lo, hi);  // sphere about the start
    if (ee > 0) {
      take(aa, inv_aa, qa - ae, qq - 2 * qe + ee - c2, lo, hi);  // sphere about the end
      // Cylinder |q_perp + t a_perp|^2 <= c^2 between the end planes
      // 0 <= (q + t a).e <= |e|^2.
      double l = lo, h = hi;
      if (ae != 0) {
        const double t0 = -qe * inv_ae, t1 = (ee - qe) * inv_ae;
        l = std::max(l, std::min(t0, t1));
        h = std::min(h, std::max(t0, t1));
      } else if (qe < 0 || qe > ee) {
        h = l - 1;  // parallel to the end planes and outside them
      }
      if (l <= h) take(a_perp2, inv_a_perp2, qa - qe * ae * inv_ee, std::max(0.0, qq - qe * qe * inv_ee) - c2, l, h);
    }
    if (!any) return false;
    lo = lo_hull;
    hi = hi_hull;
    return true;
  }

  Vec3 a, e;
  double aa, ae, ee, inv_ee, a_perp2, inv_aa, inv_a_perp2, inv_ae, c2;
};

}  // namespace cvd::cg
