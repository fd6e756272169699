#pragma once
// Linearised contact law about a static state (docs/model.md §3-§4): how the
// force and torques of one contact change when the bodies move by small
// translations and rotations. The damping vanishes at rest; what is left is
// the spring part of LAMMPS gran/hooke/history to first order:
//   normal      dF_n = -k_n (n.du) n + (k_n delta / r) P du          (the force turns with n)
//   tangential  ds   = P du - (R_i dth_i + R_j dth_j) x n             (s += v_t dt, v_t of docs/model.md §3)
//               dF_t = -k_t ds - (F_t0 . dn) n                        (projection of s onto the new plane)
//   torques     dT_i = -R_i (dn x F_t0 + n x dF_t),  dT_j likewise with R_j
// with du = du_i - du_j, P = I - n n^T, dn = P du / r, F_t0 the standing
// tangential force. A sliding or frictionless contact has no tangential
// stiffness (its force is held by the Coulomb limit). Walls: the same with
// R_j = 0, du_j = dth_j = 0 and a fixed normal.
#include <array>

#include "common/vec3.hpp"

namespace cvd::dem::stiffness {

inline Vec3 add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3 scale(double s, const Vec3& a) { return {s * a[0], s * a[1], s * a[2]}; }
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline Vec3 project(const Vec3& n, const Vec3& v) { return sub(v, scale(dot(n, v), n)); }

// The standing state of one contact.
struct ContactState {
  Vec3 n;             // unit normal, from j (or the wall) towards i
  double r;           // centre distance (pair) or centre-to-plane distance (wall)
  double f_normal;    // k_n delta, > 0 in compression [mg]
  Vec3 f_tangential;  // standing tangential force on i [mg]
  double ri, rj;      // radii; rj = 0 for a wall
  double kn, kt;      // kt = 0: no tangential stiffness (sliding, frictionless)
  bool wall;
  // A contact sliding at the Coulomb limit along the unit history direction
  // `slip` (|slip| = 1) keeps k_t across the slip only: its force stays at
  // mu F_n and turns with the history, dF_t = -k_t (I - slip slip^T) ds (the
  // consistent tangent of the cap, since mu F_n / |s| = k_t; the coupling
  // to dF_n along slip is left out to keep K symmetric). Zero: sticking.
  Vec3 slip{0, 0, 0};
};

// Increments of one contact for given body increments.
struct Increment {
  Vec3 force_i, torque_i, torque_j;  // the force on j is -force_i
};

inline Increment increment(const ContactState& c, const Vec3& du_i, const Vec3& dth_i,
                           const Vec3& du_j, const Vec3& dth_j) {
  const Vec3 du = c.wall ? du_i : sub(du_i, du_j);
  const Vec3 dn = c.wall ? Vec3{0, 0, 0} : scale(1.0 / c.r, project(c.n, du));
  const Vec3 df_normal = add(scale(-c.kn * dot(c.n, du), c.n), scale(c.f_normal, dn));
  Vec3 df_tangential{0, 0, 0};
  if (c.kt > 0) {
    const Vec3 spin = c.wall ? scale(c.ri, dth_i) : add(scale(c.ri, dth_i), scale(c.rj, dth_j));
    Vec3 ds = sub(project(c.n, du), cross(spin, c.n));
    ds = sub(ds, scale(dot(ds, c.slip), c.slip));
    df_tangential = sub(scale(-c.kt, ds), scale(dot(c.f_tangential, dn), c.n));
  }
  const Vec3 lever = add(cross(dn, c.f_tangential), cross(c.n, df_tangential));
  return {add(df_normal, df_tangential), scale(-c.ri, lever), scale(-c.rj, lever)};
}

}  // namespace cvd::dem::stiffness
