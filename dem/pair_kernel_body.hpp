// The pair kernel (pair_kernel.hpp), included once by each of
// pair_kernel_{portable,avx512}.cpp, each compiled for its instruction set
// and defining CVD_DEM_KERNEL_VARIANT as the name of its entry point.
// No include guard on purpose: one inclusion per translation unit.
#include <algorithm>
#include <cmath>
#include <cstdint>
// The lane loops' route: AVX-512 or AVX2 + FMA (FMA for the exp-free
// selects only; -ffp-contract=off keeps every multiply and add separate).
#if defined(__AVX512F__) || defined(__AVX2__)
#define CVD_DEM_VECTOR_LANES 1
#endif
#if defined(CVD_DEM_VECTOR_LANES)
// GCC 12 reports its own _mm512_undefined_pd() inside the unpack and gather
// intrinsics as maybe uninitialised; the warning is about the header.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop
#endif

#include "dem/integrate_blocks.hpp"
#include "dem/pair_kernel.hpp"

#if !defined(CVD_DEM_KERNEL_VARIANT)
#error "define CVD_DEM_KERNEL_VARIANT before including pair_kernel_body.hpp"
#endif

namespace cvd::dem::detail {
namespace {

constexpr int L = PairBlocks::lanes;
constexpr int W = BodyRecords::width;

#if defined(__AVX512F__)
// The neighbours of one slot's lanes: nj[c][l] is value c (x y z vx vy vz
// wx wy wz) of lane l's neighbour.
inline void load_neighbours(const double* __restrict rec, const double* __restrict wz,
                            const std::int64_t* __restrict nb, double (*__restrict nj)[L]) {
  // Eight records (one cache line each), transposed in registers.
  __m512d r[L];
  for (int l = 0; l < L; ++l) r[l] = _mm512_load_pd(rec + W * nb[l]);
  __m512d t[L], u[L];
  for (int k = 0; k < L; k += 2) {
    t[k] = _mm512_unpacklo_pd(r[k], r[k + 1]);      // elements 0 2 4 6 of k, k+1
    t[k + 1] = _mm512_unpackhi_pd(r[k], r[k + 1]);  // elements 1 3 5 7
  }
  const __m512i lo = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
  const __m512i hi = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
  for (int k = 0; k < L; k += 4) {
    u[k] = _mm512_permutex2var_pd(t[k], lo, t[k + 2]);          // element 0 | 4 of k..k+3
    u[k + 1] = _mm512_permutex2var_pd(t[k], hi, t[k + 2]);      // 2 | 6
    u[k + 2] = _mm512_permutex2var_pd(t[k + 1], lo, t[k + 3]);  // 1 | 5
    u[k + 3] = _mm512_permutex2var_pd(t[k + 1], hi, t[k + 3]);  // 3 | 7
  }
  const __m512i first = _mm512_setr_epi64(0, 1, 2, 3, 8, 9, 10, 11);
  const __m512i second = _mm512_setr_epi64(4, 5, 6, 7, 12, 13, 14, 15);
  const int element[4][2] = {{0, 4}, {2, 6}, {1, 5}, {3, 7}};
  for (int k = 0; k < 4; ++k) {
    _mm512_store_pd(nj[element[k][0]], _mm512_permutex2var_pd(u[k], first, u[k + 4]));
    _mm512_store_pd(nj[element[k][1]], _mm512_permutex2var_pd(u[k], second, u[k + 4]));
  }
  _mm512_store_pd(nj[8], _mm512_i64gather_pd(_mm512_loadu_si512(nb), wz, 8));
}
#elif defined(__AVX2__)
// The neighbours of one slot's lanes, as above with 256-bit registers: each
// record's two halves, transposed four lanes at a time (4 x 4 blocks).
inline void load_neighbours(const double* __restrict rec, const double* __restrict wz,
                            const std::int64_t* __restrict nb, double (*__restrict nj)[L]) {
  for (int g = 0; g < L; g += 4) {
    for (int h = 0; h < W; h += 4) {
      const __m256d r0 = _mm256_load_pd(rec + W * nb[g] + h);
      const __m256d r1 = _mm256_load_pd(rec + W * nb[g + 1] + h);
      const __m256d r2 = _mm256_load_pd(rec + W * nb[g + 2] + h);
      const __m256d r3 = _mm256_load_pd(rec + W * nb[g + 3] + h);
      const __m256d t0 = _mm256_unpacklo_pd(r0, r1);  // elements 0 2 of lanes 0 1
      const __m256d t1 = _mm256_unpackhi_pd(r0, r1);  // elements 1 3
      const __m256d t2 = _mm256_unpacklo_pd(r2, r3);
      const __m256d t3 = _mm256_unpackhi_pd(r2, r3);
      _mm256_store_pd(nj[h] + g, _mm256_permute2f128_pd(t0, t2, 0x20));
      _mm256_store_pd(nj[h + 1] + g, _mm256_permute2f128_pd(t1, t3, 0x20));
      _mm256_store_pd(nj[h + 2] + g, _mm256_permute2f128_pd(t0, t2, 0x31));
      _mm256_store_pd(nj[h + 3] + g, _mm256_permute2f128_pd(t1, t3, 0x31));
    }
    for (int l = g; l < g + 4; ++l) nj[8][l] = wz[nb[l]];
  }
}
#endif

#if defined(CVD_DEM_VECTOR_LANES)
struct TangentialForce {
  double fs1, fs2, fs3;
};

// law::evaluate's tangential part for one lane, written out operation for
// operation and branch-free, for the pair and the wall lanes: the relative
// tangential velocity at the contact, the history step and the spring and
// dashpot capped at the Coulomb limit. (s0, s1, s2) is the stored shear,
// updated in place.
template <bool Update>
inline TangentialForce tangential_lane(double dx, double dy, double dz, double rsqinv, double r,
                                       double vr1, double vr2, double vr3, double vnnr, double wr1,
                                       double wr2, double wr3, double ccel, double meff, double kt,
                                       double gamma_t, double mu, double dt, double& s0,
                                       double& s1, double& s2) {
  // Tangential velocity at the contact.
  const double vt1 = vr1 - dx * vnnr * rsqinv;
  const double vt2 = vr2 - dy * vnnr * rsqinv;
  const double vt3 = vr3 - dz * vnnr * rsqinv;
  const double vtr1 = vt1 - (dz * wr2 - dy * wr3);
  const double vtr2 = vt2 - (dx * wr3 - dz * wr1);
  const double vtr3 = vt3 - (dy * wr1 - dx * wr2);
  // History: increment, |s|^2, projection (law::advance_history).
  if (Update) {
    s0 += vtr1 * dt;
    s1 += vtr2 * dt;
    s2 += vtr3 * dt;
  }
  const double shrmag_sq = s0 * s0 + s1 * s1 + s2 * s2;
  double rsht = s0 * dx + s1 * dy + s2 * dz;
  rsht *= rsqinv;
  if (Update) {
    s0 -= rsht * dx;
    s1 -= rsht * dy;
    s2 -= rsht * dz;
  }
  // Tangential spring and dashpot, then the Coulomb cap (law::coulomb_cap:
  // its early exit below (1 - 1e-12) fn^2 decides as fsmag > fn does).
  double fs1 = -(kt * s0 + meff * gamma_t * vtr1);
  double fs2 = -(kt * s1 + meff * gamma_t * vtr2);
  double fs3 = -(kt * s2 + meff * gamma_t * vtr3);
  const double fsmag = std::sqrt(fs1 * fs1 + fs2 * fs2 + fs3 * fs3);
  const double fn = mu * std::fabs(ccel * r);
  const bool sliding = fsmag > fn;
  const bool history = shrmag_sq != 0.0;
  const double ratio = fn / fsmag;
  const double cd = meff * gamma_t;
  const double c1 = cd * vtr1 / kt, c2 = cd * vtr2 / kt, c3 = cd * vtr3 / kt;
  const bool rescale = sliding && history;
  s0 = rescale ? ratio * (s0 + c1) - c1 : s0;
  s1 = rescale ? ratio * (s1 + c2) - c2 : s1;
  s2 = rescale ? ratio * (s2 + c3) - c3 : s2;
  fs1 = sliding ? (history ? fs1 * ratio : 0.0) : fs1;
  fs2 = sliding ? (history ? fs2 * ratio : 0.0) : fs2;
  fs3 = sliding ? (history ? fs3 * ratio : 0.0) : fs3;
  return {fs1, fs2, fs3};
}
#endif

// One block of L particles: every slot's law in one branch-free vector loop
// over the lanes (law::evaluate written out operation for operation, with
// selects for the cap); the force on i is summed per lane, the force on j
// goes to the slot's j-side buffer.
// Tail: the last, partly filled block (its lanes are clamped to the last
// particle and gathered instead of loaded).
template <bool Update, bool Uniform, bool Tail>
double block_forces(const Particles& p, const BodyRecords& records, PairBlocks& pb,
                    const law::Params& lp, int b, const ForceArrays& out) {
  const double* __restrict x = p.x.data();
  const double* __restrict y = p.y.data();
  const double* __restrict z = p.z.data();
  const double* __restrict rad = p.radius.data();
  const double* __restrict m = p.mass.data();
  const double* __restrict vx = p.vx.data();
  const double* __restrict vy = p.vy.data();
  const double* __restrict vz = p.vz.data();
  const double* __restrict wx = p.wx.data();
  const double* __restrict wy = p.wy.data();
  const double* __restrict wz = p.wz.data();
  const double* __restrict rec = records.data();
  // 64-bit indices, like nbr: GCC then vectorises the lane loop 8 wide.
  const std::int64_t last = pb.particles - 1;
  const std::int64_t i0 = static_cast<std::int64_t>(L) * b;
#if defined(CVD_DEM_VECTOR_LANES)
  const double kn = lp.kn, kt = lp.kt, gamma_n = lp.gamma_n, gamma_t = lp.gamma_t, mu = lp.mu,
               dt = lp.dt;
#endif
  // Equal spheres: one radius, and m_eff once by the per-pair formula.
  const double rad_uniform = rad[0];
  const double meff_uniform = law::effective_mass(m[0], m[0]);

  alignas(64) double sfx[L] = {}, sfy[L] = {}, sfz[L] = {};
  alignas(64) double stx[L] = {}, sty[L] = {}, stz[L] = {};
  alignas(64) double sov[L] = {};
#if defined(CVD_DEM_VECTOR_LANES)
  alignas(64) double nj[9][L];
#endif
  const int s_end = pb.slot_begin[b + 1];
  for (int s = pb.slot_begin[b]; s < s_end; ++s) {
    const std::int64_t* __restrict nb = pb.nbr.data() + L * s;
    double* __restrict sh = pb.shear.data() + 3 * L * s;
    double* __restrict js = pb.j_side.data() + 6 * L * s;
#if !defined(CVD_DEM_VECTOR_LANES)
    // Without vector lanes (no masked operations, emulated or slow gathers) the
    // lanes are evaluated one by one by law::evaluate, which skips the cap
    // below the Coulomb limit; the same arithmetic, so the same bits.
    for (std::int64_t l = 0; l < L; ++l) {
      const std::int64_t i = Tail ? std::min(i0 + l, last) : i0 + l;
      const std::int64_t j = nb[l];
      const double* rj = rec + W * j;
      const double dx = x[i] - rj[0], dy = y[i] - rj[1], dz = z[i] - rj[2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      const double radi = Uniform ? rad_uniform : rad[i], radj = Uniform ? rad_uniform : rad[j];
      const double radsum = radi + radj;
      if (j == i || !(rsq < radsum * radsum)) {
        sh[l] = sh[L + l] = sh[2 * L + l] = 0.0;
        for (int c = 0; c < 6; ++c) js[c * L + l] = 0.0;
        continue;
      }
      const law::Geometry g = law::make_geometry(dx, dy, dz);
      const law::Vec wr = law::rotation_rate(radi, wx[i], wy[i], wz[i], radj, rj[6], rj[7], wz[j], g);
      const double meff = Uniform ? meff_uniform : law::effective_mass(m[i], m[j]);
      double s3[3] = {sh[l], sh[L + l], sh[2 * L + l]};
      const law::Result res = law::evaluate(lp, g, radsum, meff, vx[i] - rj[3], vy[i] - rj[4],
                                            vz[i] - rj[5], wr.x, wr.y, wr.z, s3, Update);
      sh[l] = s3[0], sh[L + l] = s3[1], sh[2 * L + l] = s3[2];
      sfx[l] += res.fx;
      sfy[l] += res.fy;
      sfz[l] += res.fz;
      stx[l] -= radi * res.tor1;
      sty[l] -= radi * res.tor2;
      stz[l] -= radi * res.tor3;
      js[l] = res.fx;
      js[L + l] = res.fy;
      js[2 * L + l] = res.fz;
      js[3 * L + l] = radj * res.tor1;
      js[4 * L + l] = radj * res.tor2;
      js[5 * L + l] = radj * res.tor3;
      sov[l] = std::max(sov[l], radsum - g.r);
    }
#else
    load_neighbours(rec, wz, nb, nj);
#pragma omp simd
    for (std::int64_t l = 0; l < L; ++l) {
      const std::int64_t i = Tail ? std::min(i0 + l, last) : i0 + l;
      const std::int64_t j = nb[l];
      const double xj = nj[0][l], yj = nj[1][l], zj = nj[2][l];
      const double vxj = nj[3][l], vyj = nj[4][l], vzj = nj[5][l];
      const double wxj = nj[6][l], wyj = nj[7][l], wzj = nj[8][l];
      const double dx = x[i] - xj, dy = y[i] - yj, dz = z[i] - zj;
      const double rsq = dx * dx + dy * dy + dz * dz;
      const double radi = Uniform ? rad_uniform : rad[i], radj = Uniform ? rad_uniform : rad[j];
      const double radsum = radi + radj;
      // j == i pads a lane with fewer neighbours than the block's slots.
      const bool touching = (j != i) & (rsq < radsum * radsum);
      const double r = std::sqrt(rsq);
      const double rinv = 1.0 / r;
      const double rsqinv = 1.0 / rsq;
      const double wr1 = (radi * wx[i] + radj * wxj) * rinv;
      const double wr2 = (radi * wy[i] + radj * wyj) * rinv;
      const double wr3 = (radi * wz[i] + radj * wzj) * rinv;
      const double meff = Uniform ? meff_uniform : m[i] * m[j] / (m[i] + m[j]);
      const double vr1 = vx[i] - vxj, vr2 = vy[i] - vyj, vr3 = vz[i] - vzj;
      // Normal: spring minus dashpot, as a coefficient of d.
      const double vnnr = vr1 * dx + vr2 * dy + vr3 * dz;
      const double damp = meff * gamma_n * vnnr * rsqinv;
      const double ccel = kn * (radsum - r) * rinv - damp;
      double s0 = sh[l], s1 = sh[L + l], s2 = sh[2 * L + l];
      const TangentialForce ft = tangential_lane<Update>(dx, dy, dz, rsqinv, r, vr1, vr2, vr3, vnnr,
                                                         wr1, wr2, wr3, ccel, meff, kt, gamma_t,
                                                         mu, dt, s0, s1, s2);
      const double fs1 = ft.fs1, fs2 = ft.fs2, fs3 = ft.fs3;
      // A pair not touching loses its history.
      sh[l] = touching ? s0 : 0.0;
      sh[L + l] = touching ? s1 : 0.0;
      sh[2 * L + l] = touching ? s2 : 0.0;
      const double fx = touching ? dx * ccel + fs1 : 0.0;
      const double fy = touching ? dy * ccel + fs2 : 0.0;
      const double fz = touching ? dz * ccel + fs3 : 0.0;
      // (d x F_t) / r: the torque on i is -R_i times it, on j -R_j times it.
      const double t1 = touching ? rinv * (dy * fs3 - dz * fs2) : 0.0;
      const double t2 = touching ? rinv * (dz * fs1 - dx * fs3) : 0.0;
      const double t3 = touching ? rinv * (dx * fs2 - dy * fs1) : 0.0;
      sfx[l] += fx;
      sfy[l] += fy;
      sfz[l] += fz;
      stx[l] -= radi * t1;
      sty[l] -= radi * t2;
      stz[l] -= radi * t3;
      js[l] = fx;
      js[L + l] = fy;
      js[2 * L + l] = fz;
      js[3 * L + l] = radj * t1;
      js[4 * L + l] = radj * t2;
      js[5 * L + l] = radj * t3;
      sov[l] = std::max(sov[l], touching ? radsum - r : 0.0);
    }
#endif
  }
  const int count = Tail ? static_cast<int>(pb.particles - i0) : L;
  double max_overlap = 0;
  for (int l = 0; l < count; ++l) {
    out.fx[i0 + l] = sfx[l];
    out.fy[i0 + l] = sfy[l];
    out.fz[i0 + l] = sfz[l];
    out.tx[i0 + l] = stx[l];
    out.ty[i0 + l] = sty[l];
    out.tz[i0 + l] = stz[l];
    max_overlap = std::max(max_overlap, sov[l]);
  }
  return max_overlap;
}

#if defined(CVD_DEM_VECTOR_LANES)
// Wall w on particle i, as wall_force in forces.cpp does it: law::evaluate
// with the wall's radius 0, velocity 0 and m_eff = m_i, branch-free for a
// vector lane. (s0, s1, s2) is the particle's stored wall shear, updated in
// place and zeroed when it does not touch; the force and torque are zero
// then.
struct WallLane {
  double fx, fy, fz, tx, ty, tz, overlap;
  std::int64_t touching;  // 0 or 1; 64-bit, so that the lanes are as wide as the doubles'
};

template <bool Update>
inline WallLane wall_lane(double c, double position, bool above, int axis, double radi, double meff,
                          double vr1, double vr2, double vr3, double wxi, double wyi, double wzi,
                          const law::Params& lp, double& s0, double& s1, double& s2) {
  // wall_offset: the distance vector from the plane, zero off its axis.
  const double d = above ? c - position : -(position - c);
  const double dx = axis == 0 ? d : 0.0, dy = axis == 1 ? d : 0.0, dz = axis == 2 ? d : 0.0;
  const double rsq = dx * dx + dy * dy + dz * dz;
  const bool touching = !(rsq > radi * radi);
  const double r = std::sqrt(rsq);
  const double rinv = 1.0 / r;
  const double rsqinv = 1.0 / rsq;
  const double wr1 = radi * wxi * rinv;
  const double wr2 = radi * wyi * rinv;
  const double wr3 = radi * wzi * rinv;
  const double vnnr = vr1 * dx + vr2 * dy + vr3 * dz;
  const double damp = meff * lp.gamma_n * vnnr * rsqinv;
  const double ccel = lp.kn * (radi - r) * rinv - damp;
  const TangentialForce ft = tangential_lane<Update>(dx, dy, dz, rsqinv, r, vr1, vr2, vr3, vnnr, wr1, wr2, wr3,
                                                     ccel, meff, lp.kt, lp.gamma_t, lp.mu, lp.dt, s0, s1, s2);
  const double fs1 = ft.fs1, fs2 = ft.fs2, fs3 = ft.fs3;
  s0 = touching ? s0 : 0.0;
  s1 = touching ? s1 : 0.0;
  s2 = touching ? s2 : 0.0;
  WallLane out;
  out.touching = touching ? 1 : 0;
  out.fx = touching ? dx * ccel + fs1 : 0.0;
  out.fy = touching ? dy * ccel + fs2 : 0.0;
  out.fz = touching ? dz * ccel + fs3 : 0.0;
  out.tx = touching ? radi * (rinv * (dy * fs3 - dz * fs2)) : 0.0;
  out.ty = touching ? radi * (rinv * (dz * fs1 - dx * fs3)) : 0.0;
  out.tz = touching ? radi * (rinv * (dx * fs2 - dy * fs1)) : 0.0;
  out.overlap = touching ? radi - r : 0.0;
  return out;
}

// Wall w on its listed particles idx[0 .. n) (ascending, distinct), adding
// into p.f, p.t in the order of wall_force (each particle's wall terms in
// wall order): the lanes gather their particles' data and compute
// wall_lane; AVX-512 scatters the results from the vector loop, AVX2 (no
// scatter) stores them per lane and adds them in a scalar loop after.
template <bool Update>
double wall_lanes(Particles& p, WallList& wl, const law::Params& lp, const WallPlane& plane,
                  const int* __restrict idx, int n) {
  const double* __restrict x = p.x.data();
  const double* __restrict y = p.y.data();
  const double* __restrict z = p.z.data();
  const double* __restrict rad = p.radius.data();
  const double* __restrict m = p.mass.data();
  const double* __restrict vx = p.vx.data();
  const double* __restrict vy = p.vy.data();
  const double* __restrict vz = p.vz.data();
  const double* __restrict wx = p.wx.data();
  const double* __restrict wy = p.wy.data();
  const double* __restrict wz = p.wz.data();
  double* __restrict fxa = p.fx.data();
  double* __restrict fya = p.fy.data();
  double* __restrict fza = p.fz.data();
  double* __restrict txa = p.tx.data();
  double* __restrict tya = p.ty.data();
  double* __restrict tza = p.tz.data();
  double* __restrict shear = wl.shear.data();
  const int axis = plane.axis;
  const double* __restrict coord = axis == 0 ? x : axis == 1 ? y : z;
  const double position = plane.position;
  const bool above = plane.sign > 0;
  double max_overlap = 0;
#if defined(__AVX512F__)
#pragma omp simd reduction(max : max_overlap)
  for (int k = 0; k < n; ++k) {
    const std::int64_t i = idx[k];
    double* sh = shear + 3 * i;
    double s0 = sh[0], s1 = sh[1], s2 = sh[2];
    const WallLane o = wall_lane<Update>(coord[i], position, above, axis, rad[i], m[i], vx[i], vy[i], vz[i], wx[i],
                                         wy[i], wz[i], lp, s0, s1, s2);
    sh[0] = s0;
    sh[1] = s1;
    sh[2] = s2;
    if (o.touching) {
      fxa[i] += o.fx;
      fya[i] += o.fy;
      fza[i] += o.fz;
      txa[i] -= o.tx;
      tya[i] -= o.ty;
      tza[i] -= o.tz;
    }
    max_overlap = std::max(max_overlap, o.overlap);
  }
#else
  constexpr int chunk = 8;
  for (int k0 = 0; k0 < n; k0 += chunk) {
    const int count = std::min(chunk, n - k0);
    alignas(64) double s0[chunk], s1[chunk], s2[chunk];
    alignas(64) double ofx[chunk], ofy[chunk], ofz[chunk], otx[chunk], oty[chunk], otz[chunk];
    alignas(64) double ovl[chunk];
    alignas(64) std::int64_t touching[chunk];
    // 64-bit indices, so that the lanes are 4 wide as the doubles.
    alignas(64) std::int64_t ii[chunk];
    for (int l = 0; l < count; ++l) {
      ii[l] = idx[k0 + l];
      const double* sh = shear + 3 * ii[l];
      s0[l] = sh[0], s1[l] = sh[1], s2[l] = sh[2];
    }
#pragma omp simd
    for (int l = 0; l < count; ++l) {
      const std::int64_t i = ii[l];
      const WallLane o = wall_lane<Update>(coord[i], position, above, axis, rad[i], m[i], vx[i], vy[i], vz[i],
                                           wx[i], wy[i], wz[i], lp, s0[l], s1[l], s2[l]);
      ofx[l] = o.fx, ofy[l] = o.fy, ofz[l] = o.fz;
      otx[l] = o.tx, oty[l] = o.ty, otz[l] = o.tz;
      ovl[l] = o.overlap;
      touching[l] = o.touching;
    }
    for (int l = 0; l < count; ++l) {
      const std::int64_t i = ii[l];
      double* sh = shear + 3 * i;
      sh[0] = s0[l], sh[1] = s1[l], sh[2] = s2[l];
      if (touching[l]) {
        fxa[i] += ofx[l];
        fya[i] += ofy[l];
        fza[i] += ofz[l];
        txa[i] -= otx[l];
        tya[i] -= oty[l];
        tza[i] -= otz[l];
      }
      max_overlap = std::max(max_overlap, ovl[l]);
    }
  }
#endif
  return max_overlap;
}
#endif

template <bool Update, bool Uniform>
double blocks_forces(const Particles& p, const BodyRecords& rec, PairBlocks& pb,
                     const law::Params& lp, int b0, int b1, const ForceArrays& out) {
  double max_overlap = 0;
  const int full_blocks = pb.particles / L;  // blocks with every lane a particle
  for (int b = b0; b < b1; ++b)
    max_overlap =
        std::max(max_overlap, b < full_blocks
                                  ? block_forces<Update, Uniform, false>(p, rec, pb, lp, b, out)
                                  : block_forces<Update, Uniform, true>(p, rec, pb, lp, b, out));
  return max_overlap;
}

}  // namespace

double CVD_DEM_KERNEL_VARIANT(const Particles& p, const BodyRecords& rec, PairBlocks& pb,
                              const law::Params& lp, bool update, bool uniform, int b0, int b1,
                              const ForceArrays& out) {
  if (update)
    return uniform ? blocks_forces<true, true>(p, rec, pb, lp, b0, b1, out)
                   : blocks_forces<true, false>(p, rec, pb, lp, b0, b1, out);
  return uniform ? blocks_forces<false, true>(p, rec, pb, lp, b0, b1, out)
                 : blocks_forces<false, false>(p, rec, pb, lp, b0, b1, out);
}

#if defined(CVD_DEM_VECTOR_LANES)
double CVD_DEM_WALL_VARIANT(Particles& p, WallList& wl, const law::Params& lp,
                            const WallPlane& plane, bool update, const int* idx, int n) {
  return update ? wall_lanes<true>(p, wl, lp, plane, idx, n)
                : wall_lanes<false>(p, wl, lp, plane, idx, n);
}
#endif

bool CVD_DEM_INITIAL_VARIANT(Particles& p, BodyRecords& records, const NeighbourList& nl,
                             double trigger, double dt, int begin, int end) {
  return initial_integrate_block(p, records, nl, trigger, dt, begin, end);
}

void CVD_DEM_FINAL_VARIANT(Particles& p, double dt, int begin, int end) {
  final_integrate_block(p, dt, begin, end);
}

}  // namespace cvd::dem::detail
