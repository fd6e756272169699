#pragma once
// The linear spring-dashpot contact with tangential history and a Coulomb
// cap (docs/model.md §3), split into small stateless kernels that the force
// loop and the tests call directly.
//
// Reference: LAMMPS 29 Sep 2021 (Update 2), pair gran/hooke/history
// (src/GRANULAR/pair_gran_hooke_history.cpp) and fix wall/gran hooke/history
// (src/GRANULAR/fix_wall_gran.cpp). The kernels follow that code's order of
// floating-point operations so that one state gives the same forces to
// round-off. The choices that decide agreement, as LAMMPS makes them:
//  - the damping sees the velocities the integrator hands the force call
//    (half-step velocities under velocity Verlet);
//  - forces are written as scalars times the branch vector dx = x_i - x_j,
//    not the unit normal: F_n = ccel * dx with ccel = k_n delta / r - damp;
//  - the history s is first incremented by v_t dt, then projected onto the
//    tangent plane (not rotated: its length shrinks by the projection);
//  - the Coulomb cap uses the damped normal force |ccel r|, and rescales s so
//    that k_t s + m_eff gamma_t v_t reproduces the capped force;
//  - |s| used by the cap is taken after the increment but before the
//    projection (LAMMPS' shrmag), only to test for a zero history;
//  - during a run's setup (the first force call, history_update = false) s is
//    neither incremented nor projected, but the cap may still rescale it.
// A wall is the same law with the wall's radius 0, velocity 0, and
// m_eff = m_i; the branch vector runs from the contact point on the plane to
// the particle centre.
#include <cmath>

namespace cvd::dem::law {

// Relative position of the two centres, d = x_i - x_j (or centre minus its
// projection on a wall), with the reciprocals the kernels share.
struct Geometry {
  double dx, dy, dz;
  double rsq, r, rinv, rsqinv;
};

inline Geometry make_geometry(double dx, double dy, double dz) {
  Geometry g{dx, dy, dz, dx * dx + dy * dy + dz * dz, 0, 0, 0};
  g.r = std::sqrt(g.rsq);
  g.rinv = 1.0 / g.r;
  g.rsqinv = 1.0 / g.rsq;
  return g;
}

// Normal relative velocity times r: vnnr = (v_i - v_j) . d.
inline double normal_rate(const Geometry& g, double vr1, double vr2, double vr3) {
  return vr1 * g.dx + vr2 * g.dy + vr3 * g.dz;
}

// Normal spring, as a coefficient of d: k_n (R_i + R_j - r) / r.
inline double normal_spring(double kn, double radsum, const Geometry& g) {
  return kn * (radsum - g.r) * g.rinv;
}

// Normal dashpot, as a coefficient of d: m_eff gamma_n (v_r . d) / r^2.
inline double normal_damping(double meff, double gamma_n, double vnnr, const Geometry& g) {
  return meff * gamma_n * vnnr * g.rsqinv;
}

// Tangential relative velocity at the contact point,
// v_t = v_r - (v_r.n) n - ((R_i w_i + R_j w_j) x n), written as LAMMPS does
// with d and 1/r.
struct Vec {
  double x, y, z;
};
inline Vec tangential_velocity(const Geometry& g, double vr1, double vr2, double vr3,
                               double vnnr, double wr1, double wr2, double wr3) {
  const double vn1 = g.dx * vnnr * g.rsqinv;
  const double vn2 = g.dy * vnnr * g.rsqinv;
  const double vn3 = g.dz * vnnr * g.rsqinv;
  const double vt1 = vr1 - vn1, vt2 = vr2 - vn2, vt3 = vr3 - vn3;
  return {vt1 - (g.dz * wr2 - g.dy * wr3), vt2 - (g.dx * wr3 - g.dz * wr1),
          vt3 - (g.dy * wr1 - g.dx * wr2)};
}

// Shear history step: s += v_t dt, then s -= (s.d) d / r^2. Returns |s|^2
// after the increment and before the projection: LAMMPS takes its square
// root (shrmag) only to test it against zero, which |s|^2 decides alike.
inline double advance_history(double* s, const Vec& vt, double dt, const Geometry& g,
                              bool update) {
  if (update) {
    s[0] += vt.x * dt;
    s[1] += vt.y * dt;
    s[2] += vt.z * dt;
  }
  const double shrmag_sq = s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
  double rsht = s[0] * g.dx + s[1] * g.dy + s[2] * g.dz;
  rsht *= g.rsqinv;
  if (update) {
    s[0] -= rsht * g.dx;
    s[1] -= rsht * g.dy;
    s[2] -= rsht * g.dz;
  }
  return shrmag_sq;
}

// Tangential spring and dashpot: F_t = -(k_t s + m_eff gamma_t v_t).
inline Vec tangential_force(double kt, double meff, double gamma_t, const double* s,
                            const Vec& vt) {
  return {-(kt * s[0] + meff * gamma_t * vt.x), -(kt * s[1] + meff * gamma_t * vt.y),
          -(kt * s[2] + meff * gamma_t * vt.z)};
}

// Coulomb cap: if |F_t| > mu |ccel r| scale F_t to that length and reset s so
// that the spring and dashpot give the capped force. Returns true when the
// contact slides. |F_t| is only square-rooted near or beyond the limit; the
// decision itself is LAMMPS' test on the rooted values.
inline bool coulomb_cap(double mu, double ccel, const Geometry& g, double kt, double meff,
                        double gamma_t, double shrmag_sq, double* s, const Vec& vt, Vec& fs) {
  const double fs_sq = fs.x * fs.x + fs.y * fs.y + fs.z * fs.z;
  const double fn = mu * std::fabs(ccel * g.r);
  if (fs_sq < fn * fn * (1.0 - 1e-12)) return false;  // clearly below the limit
  const double fsmag = std::sqrt(fs_sq);
  if (!(fsmag > fn)) return false;
  if (shrmag_sq != 0.0) {
    const double c = meff * gamma_t;
    s[0] = (fn / fsmag) * (s[0] + c * vt.x / kt) - c * vt.x / kt;
    s[1] = (fn / fsmag) * (s[1] + c * vt.y / kt) - c * vt.y / kt;
    s[2] = (fn / fsmag) * (s[2] + c * vt.z / kt) - c * vt.z / kt;
    fs.x *= fn / fsmag;
    fs.y *= fn / fsmag;
    fs.z *= fn / fsmag;
  } else {
    fs = {0, 0, 0};
  }
  return true;
}

// Everything one contact needs. Body j may be a wall (radius 0, at rest).
struct Params {
  double kn, kt, gamma_n, gamma_t, mu, dt;
};

// Result on body i; body j receives -force and torque_j = -R_j * tor.
struct Result {
  double fx, fy, fz;        // total contact force on i
  double tor1, tor2, tor3;  // (d x F_t) / r; torque_i = -R_i * tor
  double fnx, fny, fnz;     // normal part of the force on i (for output)
  bool sliding;
};

// The whole contact: normal, damping, tangential with history and cap.
// v_r = v_i - v_j; wr = (R_i w_i + R_j w_j) / r.
inline Result evaluate(const Params& p, const Geometry& g, double radsum, double meff,
                       double vr1, double vr2, double vr3, double wr1, double wr2, double wr3,
                       double* shear, bool update) {
  const double vnnr = normal_rate(g, vr1, vr2, vr3);
  const double damp = normal_damping(meff, p.gamma_n, vnnr, g);
  const double ccel = normal_spring(p.kn, radsum, g) - damp;
  const Vec vt = tangential_velocity(g, vr1, vr2, vr3, vnnr, wr1, wr2, wr3);
  const double shrmag_sq = advance_history(shear, vt, p.dt, g, update);
  Vec fs = tangential_force(p.kt, meff, p.gamma_t, shear, vt);
  const bool sliding =
      coulomb_cap(p.mu, ccel, g, p.kt, meff, p.gamma_t, shrmag_sq, shear, vt, fs);
  Result res;
  res.fnx = g.dx * ccel;
  res.fny = g.dy * ccel;
  res.fnz = g.dz * ccel;
  res.fx = res.fnx + fs.x;
  res.fy = res.fny + fs.y;
  res.fz = res.fnz + fs.z;
  res.tor1 = g.rinv * (g.dy * fs.z - g.dz * fs.y);
  res.tor2 = g.rinv * (g.dz * fs.x - g.dx * fs.z);
  res.tor3 = g.rinv * (g.dx * fs.y - g.dy * fs.x);
  res.sliding = sliding;
  return res;
}

// Rotational part of the contact velocity: wr = (R_i w_i + R_j w_j) / r.
inline Vec rotation_rate(double radi, double wix, double wiy, double wiz, double radj,
                         double wjx, double wjy, double wjz, const Geometry& g) {
  return {(radi * wix + radj * wjx) * g.rinv, (radi * wiy + radj * wjy) * g.rinv,
          (radi * wiz + radj * wjz) * g.rinv};
}
// A wall: wr = R_i w_i / r (LAMMPS fix wall/gran).
inline Vec rotation_rate_wall(double radi, double wix, double wiy, double wiz,
                              const Geometry& g) {
  return {radi * wix * g.rinv, radi * wiy * g.rinv, radi * wiz * g.rinv};
}

// Effective mass m_i m_j / (m_i + m_j); m_i for a wall.
inline double effective_mass(double mi, double mj) { return mi * mj / (mi + mj); }

}  // namespace cvd::dem::law
