#pragma once
// The linear spring-dashpot contact with tangential history and a Coulomb
// cap (docs/model.md §3) and its wall form (docs/model.md §4), written once
// as small stateless sub-models (LAMMPS GRANULAR style) and one evaluator
// over them (HOOMD-blue EvaluatorPair style) that every force path calls:
// the serial half-list loop and the walls (forces.cpp), the pair kernel's
// portable, AVX2 and AVX-512 builds and their wall lanes
// (pair_kernel_body.hpp), the snapshots (engine.cpp), the static routes and
// the tests.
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
//
// No fused multiply-add: the force paths are compiled with
// -ffp-contract=off (dem/CMakeLists.txt), so each multiply and add rounds
// separately as in LAMMPS, also in the AVX2 kernel, the one build with FMA
// instructions. The order of operations alone would not stop GCC fusing.
#include <cmath>

// Every function here is inlined where it is called: in a vector loop a
// call that stays a call stops the loop vectorising, and GCC's inliner
// otherwise decides by the size of the whole translation unit.
#if defined(__GNUC__)
#define CVD_LAW_INLINE inline __attribute__((always_inline))
#else
#define CVD_LAW_INLINE inline
#endif

namespace cvd::dem::law {

// The lane type the evaluator is instantiated for. The vector kernels are
// `#pragma omp simd` loops whose lanes are plain doubles that GCC packs 4
// (AVX2) or 8 (AVX-512) wide, so a lane is a double in every build; what
// differs is whether the evaluator may branch:
//  - Scalar: one contact at a time (the serial loop, the portable kernel,
//    the snapshots); it skips contacts that do not touch and the cap's
//    square root and division below the Coulomb limit;
//  - Lane: one lane of a vector loop; branch-free, every arm computed and
//    the result selected, so that the loop if-converts and vectorises.
// The two give the same bits: the skipped work only ever feeds a value that
// is selected away (Engine.KernelRoutesAndThreadCountsGiveTheSameBits).
// Explicit vector types (GCC vector extensions, intrinsics) would need the
// square root, division and masks written per instruction set; the loop
// vectoriser already does that for both widths.
struct Scalar {
  static constexpr bool branch_free = false;
};
struct Lane {
  static constexpr bool branch_free = true;
};

struct Vec {
  double x, y, z;
};

// Relative position of the two centres, d = x_i - x_j (or centre minus its
// projection on a wall), with the reciprocals the kernels share.
struct Geometry {
  double dx, dy, dz;
  double rsq, r, rinv, rsqinv;
};

CVD_LAW_INLINE Geometry make_geometry(double dx, double dy, double dz) {
  Geometry g{dx, dy, dz, dx * dx + dy * dy + dz * dz, 0, 0, 0};
  g.r = std::sqrt(g.rsq);
  g.rinv = 1.0 / g.r;
  g.rsqinv = 1.0 / g.rsq;
  return g;
}

// Contact test (docs/model.md §3): r < R_i + R_j, as LAMMPS' rsq < radsum^2.
CVD_LAW_INLINE bool touches(double rsq, double radsum) { return rsq < radsum * radsum; }
// A wall (docs/model.md §4): LAMMPS fix wall/gran drops the contact only
// when rsq > R^2 (a centre exactly one radius away still touches).
CVD_LAW_INLINE bool touches_wall(double rsq, double radius) { return !(rsq > radius * radius); }

// Overlap delta = R_i + R_j - r (docs/model.md §3; R_j = 0 for a wall).
CVD_LAW_INLINE double overlap(double radsum, const Geometry& g) { return radsum - g.r; }

// Effective mass m_i m_j / (m_i + m_j) (docs/model.md §3); m_i for a wall.
CVD_LAW_INLINE double effective_mass(double mi, double mj) { return mi * mj / (mi + mj); }

// Rotational part of the contact velocity: wr = (R_i w_i + R_j w_j) / r.
CVD_LAW_INLINE Vec rotation_rate(double radi, double wix, double wiy, double wiz, double radj,
                         double wjx, double wjy, double wjz, const Geometry& g) {
  return {(radi * wix + radj * wjx) * g.rinv, (radi * wiy + radj * wjy) * g.rinv,
          (radi * wiz + radj * wjz) * g.rinv};
}
// A wall: wr = R_i w_i / r (LAMMPS fix wall/gran; docs/model.md §4).
CVD_LAW_INLINE Vec rotation_rate_wall(double radi, double wix, double wiy, double wiz,
                              const Geometry& g) {
  return {radi * wix * g.rinv, radi * wiy * g.rinv, radi * wiz * g.rinv};
}

// Normal relative velocity times r: vnnr = (v_i - v_j) . d.
CVD_LAW_INLINE double normal_rate(const Geometry& g, double vr1, double vr2, double vr3) {
  return vr1 * g.dx + vr2 * g.dy + vr3 * g.dz;
}

// Normal spring, as a coefficient of d: k_n (R_i + R_j - r) / r
// (docs/model.md §3, F_n's first term).
CVD_LAW_INLINE double normal_spring(double kn, double radsum, const Geometry& g) {
  return kn * (radsum - g.r) * g.rinv;
}

// Normal dashpot, as a coefficient of d: m_eff gamma_n (v_r . d) / r^2
// (docs/model.md §3, F_n's second term).
CVD_LAW_INLINE double normal_damping(double meff, double gamma_n, double vnnr, const Geometry& g) {
  return meff * gamma_n * vnnr * g.rsqinv;
}

// Tangential relative velocity at the contact point (docs/model.md §3),
// v_t = v_r - (v_r.n) n - ((R_i w_i + R_j w_j) x n), written as LAMMPS does
// with d and 1/r.
CVD_LAW_INLINE Vec tangential_velocity(const Geometry& g, double vr1, double vr2, double vr3,
                               double vnnr, double wr1, double wr2, double wr3) {
  const double vn1 = g.dx * vnnr * g.rsqinv;
  const double vn2 = g.dy * vnnr * g.rsqinv;
  const double vn3 = g.dz * vnnr * g.rsqinv;
  const double vt1 = vr1 - vn1, vt2 = vr2 - vn2, vt3 = vr3 - vn3;
  return {vt1 - (g.dz * wr2 - g.dy * wr3), vt2 - (g.dx * wr3 - g.dz * wr1),
          vt3 - (g.dy * wr1 - g.dx * wr2)};
}

// Shear history step (docs/model.md §3): s += v_t dt, then s -= (s.d) d / r^2;
// neither during setup (Update false). Returns |s|^2 after the increment and
// before the projection: LAMMPS takes its square root (shrmag) only to test
// it against zero, which |s|^2 decides alike.
template <bool Update>
CVD_LAW_INLINE double advance_history(Vec& s, const Vec& vt, double dt, const Geometry& g) {
  if (Update) {
    s.x += vt.x * dt;
    s.y += vt.y * dt;
    s.z += vt.z * dt;
  }
  const double shrmag_sq = s.x * s.x + s.y * s.y + s.z * s.z;
  double rsht = s.x * g.dx + s.y * g.dy + s.z * g.dz;
  rsht *= g.rsqinv;
  if (Update) {
    s.x -= rsht * g.dx;
    s.y -= rsht * g.dy;
    s.z -= rsht * g.dz;
  }
  return shrmag_sq;
}
// The same on a stored history s[0..3), update chosen at run time.
CVD_LAW_INLINE double advance_history(double* s, const Vec& vt, double dt, const Geometry& g,
                              bool update) {
  Vec v{s[0], s[1], s[2]};
  const double shrmag_sq = update ? advance_history<true>(v, vt, dt, g)
                                  : advance_history<false>(v, vt, dt, g);
  s[0] = v.x, s[1] = v.y, s[2] = v.z;
  return shrmag_sq;
}

// Tangential spring and dashpot (docs/model.md §3): F_t = -(k_t s + m_eff gamma_t v_t).
CVD_LAW_INLINE Vec tangential_force(double kt, double meff, double gamma_t, const Vec& s,
                            const Vec& vt) {
  return {-(kt * s.x + meff * gamma_t * vt.x), -(kt * s.y + meff * gamma_t * vt.y),
          -(kt * s.z + meff * gamma_t * vt.z)};
}

// Coulomb cap (docs/model.md §3): if |F_t| > mu |ccel r| scale F_t to that
// length and reset s so that the spring and dashpot give the capped force
// (F_t = 0 when there is no history). Returns true when the contact slides.
// The decision is LAMMPS' test on the rooted values; a Scalar lane returns
// early when |F_t|^2 is clearly below the limit, where that test cannot
// pass, and so roots |F_t| only near or beyond it.
template <class LaneType>
CVD_LAW_INLINE bool coulomb_cap(double mu, double ccel, const Geometry& g, double kt, double meff,
                        double gamma_t, double shrmag_sq, Vec& s, const Vec& vt, Vec& fs) {
  const double fs_sq = fs.x * fs.x + fs.y * fs.y + fs.z * fs.z;
  const double fn = mu * std::fabs(ccel * g.r);
  if constexpr (!LaneType::branch_free)
    if (fs_sq < fn * fn * (1.0 - 1e-12)) return false;
  const double fsmag = std::sqrt(fs_sq);
  const bool sliding = fsmag > fn;
  if constexpr (!LaneType::branch_free)
    if (!sliding) return false;
  const bool history = shrmag_sq != 0.0;
  const bool rescale = sliding && history;
  const double ratio = fn / fsmag;
  const double c = meff * gamma_t;
  const double c1 = c * vt.x / kt, c2 = c * vt.y / kt, c3 = c * vt.z / kt;
  s.x = rescale ? ratio * (s.x + c1) - c1 : s.x;
  s.y = rescale ? ratio * (s.y + c2) - c2 : s.y;
  s.z = rescale ? ratio * (s.z + c3) - c3 : s.z;
  fs.x = sliding ? (history ? fs.x * ratio : 0.0) : fs.x;
  fs.y = sliding ? (history ? fs.y * ratio : 0.0) : fs.y;
  fs.z = sliding ? (history ? fs.z * ratio : 0.0) : fs.z;
  return sliding;
}

// Everything one contact needs. Body j may be a wall (radius 0, at rest).
struct Params {
  double kn, kt, gamma_n, gamma_t, mu, dt;
};

// Result on body i; body j receives -force and torque_j = -R_j * tor.
// Value-initialised (Result{}): no contact.
struct Result {
  double fx, fy, fz;        // total contact force on i
  double tor1, tor2, tor3;  // (d x F_t) / r; torque_i = -R_i * tor (docs/model.md §3)
  double fnx, fny, fnz;     // normal part of the force on i (for output)
  double overlap;           // R_i + R_j - r; 0 when not touching
  bool sliding;
  bool touching;
};

// The whole touching contact: normal spring and dashpot, tangential with
// history and cap. v_r = v_i - v_j; wr = (R_i w_i + R_j w_j) / r; s is the
// stored history, updated in place.
template <class LaneType, bool Update>
CVD_LAW_INLINE Result evaluate(const Params& p, const Geometry& g, double radsum, double meff,
                       const Vec& vr, const Vec& wr, Vec& s) {
  const double vnnr = normal_rate(g, vr.x, vr.y, vr.z);
  const double damp = normal_damping(meff, p.gamma_n, vnnr, g);
  const double ccel = normal_spring(p.kn, radsum, g) - damp;
  const Vec vt = tangential_velocity(g, vr.x, vr.y, vr.z, vnnr, wr.x, wr.y, wr.z);
  const double shrmag_sq = advance_history<Update>(s, vt, p.dt, g);
  Vec fs = tangential_force(p.kt, meff, p.gamma_t, s, vt);
  const bool sliding =
      coulomb_cap<LaneType>(p.mu, ccel, g, p.kt, meff, p.gamma_t, shrmag_sq, s, vt, fs);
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
  res.overlap = overlap(radsum, g);
  res.sliding = sliding;
  res.touching = true;
  return res;
}

// The same with the update chosen at run time, on a stored history
// shear[0..3) (the snapshots, the static routes, the tests).
CVD_LAW_INLINE Result evaluate(const Params& p, const Geometry& g, double radsum, double meff,
                       double vr1, double vr2, double vr3, double wr1, double wr2, double wr3,
                       double* shear, bool update) {
  Vec s{shear[0], shear[1], shear[2]};
  const Vec vr{vr1, vr2, vr3}, wr{wr1, wr2, wr3};
  const Result res = update ? evaluate<Scalar, true>(p, g, radsum, meff, vr, wr, s)
                            : evaluate<Scalar, false>(p, g, radsum, meff, vr, wr, s);
  shear[0] = s.x, shear[1] = s.y, shear[2] = s.z;
  return res;
}

// A contact that does not touch (open, or a vector lane with no pair in it)
// exerts nothing and loses its history (docs/model.md §3: deleted when the
// contact opens): res and s are kept only where touching, as selects.
CVD_LAW_INLINE Result keep_if(bool touching, const Result& res, const Vec& s_new, Vec& s) {
  s.x = touching ? s_new.x : 0.0;
  s.y = touching ? s_new.y : 0.0;
  s.z = touching ? s_new.z : 0.0;
  Result out;
  out.fx = touching ? res.fx : 0.0;
  out.fy = touching ? res.fy : 0.0;
  out.fz = touching ? res.fz : 0.0;
  out.tor1 = touching ? res.tor1 : 0.0;
  out.tor2 = touching ? res.tor2 : 0.0;
  out.tor3 = touching ? res.tor3 : 0.0;
  out.fnx = touching ? res.fnx : 0.0;
  out.fny = touching ? res.fny : 0.0;
  out.fnz = touching ? res.fnz : 0.0;
  out.overlap = touching ? res.overlap : 0.0;
  out.sliding = touching && res.sliding;
  out.touching = touching;
  return out;
}

// Pair i, j (docs/model.md §3): d = x_i - x_j, v_r = v_i - v_j, spins w_i,
// w_j, m_eff given (equal spheres compute it once), s the stored history.
// `listed` false marks a vector lane that holds no pair (its neighbour is
// the particle itself). A Scalar lane returns before any root or division
// when the pair does not touch.
template <class LaneType, bool Update>
CVD_LAW_INLINE Result pair_contact(const Params& p, double dx, double dy, double dz, double radi,
                           double radj, double meff, const Vec& vr, const Vec& wi, const Vec& wj,
                           Vec& s, bool listed = true) {
  const double radsum = radi + radj;
  const bool touching = listed & touches(dx * dx + dy * dy + dz * dz, radsum);
  if constexpr (!LaneType::branch_free)
    if (!touching) {
      s = {0.0, 0.0, 0.0};
      return Result{};
    }
  const Geometry g = make_geometry(dx, dy, dz);
  const Vec wr = rotation_rate(radi, wi.x, wi.y, wi.z, radj, wj.x, wj.y, wj.z, g);
  Vec s_new = s;
  const Result res = evaluate<LaneType, Update>(p, g, radsum, meff, vr, wr, s_new);
  return keep_if(touching, res, s_new, s);
}

// Particle i on a wall (docs/model.md §4): d from the contact point on the
// plane to the centre, v and w the particle's velocity and spin, s the
// wall's stored history of i; the law with the wall's radius 0, velocity 0
// and m_eff = m_i.
template <class LaneType, bool Update>
CVD_LAW_INLINE Result wall_contact(const Params& p, double dx, double dy, double dz, double radius,
                           double mass, const Vec& v, const Vec& w, Vec& s) {
  const bool touching = touches_wall(dx * dx + dy * dy + dz * dz, radius);
  if constexpr (!LaneType::branch_free)
    if (!touching) {
      s = {0.0, 0.0, 0.0};
      return Result{};
    }
  const Geometry g = make_geometry(dx, dy, dz);
  const Vec wr = rotation_rate_wall(radius, w.x, w.y, w.z, g);
  Vec s_new = s;
  const Result res = evaluate<LaneType, Update>(p, g, radius, mass, v, wr, s_new);
  return keep_if(touching, res, s_new, s);
}

}  // namespace cvd::dem::law
