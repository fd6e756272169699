// The pair kernel (pair_kernel.hpp), included once by each of
// pair_kernel_{portable,avx2,avx512}.cpp, each compiled for its instruction
// set and defining CVD_DEM_KERNEL_VARIANT as the name of its entry point.
// The contact law itself is dem/contact_law.hpp's evaluator, instantiated
// here for this build's lane type; this file holds only the data layout
// (blocks, slots, neighbour loads) and the accumulation.
// No include guard on purpose: one inclusion per translation unit.
#include <algorithm>
#include <cmath>
#include <cstdint>
// The lane loops' route: AVX-512 or AVX2 + FMA. -ffp-contract=off
// (dem/CMakeLists.txt) keeps every multiply and add of the law separate, so
// the AVX2 build's FMA units never fuse them.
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

// The law's lane type for this build (contact_law.hpp): vector lanes are
// branch-free; the portable build evaluates the lanes one by one and skips
// what a lane does not need (no masked operations, emulated or slow
// gathers there). The same arithmetic, so the same bits.
#if defined(CVD_DEM_VECTOR_LANES)
using LaneType = law::Lane;
#else
using LaneType = law::Scalar;
#endif

// One block of L particles: every slot's law::pair_contact in one loop over
// the lanes (a vector loop on the AVX2 and AVX-512 builds); the force on i
// is summed per lane, the force on j goes to the slot's j-side buffer.
// Tail: the last, partly filled block (its lanes are clamped to the last
// particle and gathered instead of loaded).
// Long: the hot pair kernel; its lane loop must stay one body for the compiler to vectorise it (AVX2, AVX-512).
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
  // A copy, so that the compiler keeps the parameters in registers across
  // the slots (through the reference it reloads them after every store).
  const law::Params law_params = lp;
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
#if defined(CVD_DEM_VECTOR_LANES)
    load_neighbours(rec, wz, nb, nj);
#pragma omp simd
#endif
    for (std::int64_t l = 0; l < L; ++l) {
      const std::int64_t i = Tail ? std::min(i0 + l, last) : i0 + l;
      const std::int64_t j = nb[l];
#if defined(CVD_DEM_VECTOR_LANES)
      const double xj = nj[0][l], yj = nj[1][l], zj = nj[2][l];
      const double vxj = nj[3][l], vyj = nj[4][l], vzj = nj[5][l];
      const law::Vec wj{nj[6][l], nj[7][l], nj[8][l]};
#else
      const double* rj = rec + W * j;
      const double xj = rj[0], yj = rj[1], zj = rj[2];
      const double vxj = rj[3], vyj = rj[4], vzj = rj[5];
      const law::Vec wj{rj[6], rj[7], wz[j]};
#endif
      const double radi = Uniform ? rad_uniform : rad[i], radj = Uniform ? rad_uniform : rad[j];
      const double dx = x[i] - xj, dy = y[i] - yj, dz = z[i] - zj;
      // j == i pads a lane with fewer neighbours than the block's slots.
      const bool listed = j != i;
      if constexpr (!LaneType::branch_free)
        // One by one, a pair that does not touch is skipped before its data
        // are read (law::pair_contact would return no force and a deleted
        // history, as here; the test is its own, so the same decision).
        if (!(listed && law::touches(dx * dx + dy * dy + dz * dz, radi + radj))) {
          sh[l] = sh[L + l] = sh[2 * L + l] = 0.0;
          for (int c = 0; c < 6; ++c) js[c * L + l] = 0.0;
          continue;
        }
      const double meff = Uniform ? meff_uniform : law::effective_mass(m[i], m[j]);
      law::Vec s3{sh[l], sh[L + l], sh[2 * L + l]};
      const law::Result res = law::pair_contact<LaneType, Update>(
          law_params, dx, dy, dz, radi, radj, meff,
          {vx[i] - vxj, vy[i] - vyj, vz[i] - vzj}, {wx[i], wy[i], wz[i]}, wj, s3, listed);
      sh[l] = s3.x, sh[L + l] = s3.y, sh[2 * L + l] = s3.z;
      // The torque on i is -R_i tor, on j -R_j tor.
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
      sov[l] = std::max(sov[l], res.overlap);
    }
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
// Wall w on particle i, as wall_force in forces.cpp does it:
// law::wall_contact for one lane. s is the particle's stored wall shear,
// updated in place (zeroed when it does not touch; the force and torque are
// zero then).
template <class Lanes, bool Update>
CVD_LAW_INLINE law::Result wall_lane(const WallPlane& plane, double c, double radi, double mass,
                                     const law::Vec& v, const law::Vec& w, const law::Params& lp,
                                     law::Vec& s) {
  const double d = wall_distance(plane, c);
  const int axis = plane.axis;
  return law::wall_contact<Lanes, Update>(lp, axis == 0 ? d : 0.0, axis == 1 ? d : 0.0,
                                          axis == 2 ? d : 0.0, radi, mass, v, w, s);
}
// Wall w on its listed particles idx[0 .. n) (ascending, distinct), adding
// into p.f, p.t in the order of wall_force (each particle's wall terms in
// wall order): the lanes gather their particles' data and compute
// wall_lane; AVX-512 scatters the results from the vector loop, AVX2 (no
// scatter) stores them per lane and adds them in a scalar loop after.
// Long: the hot wall kernel; its gather, lane loop and scatter must stay one body for the compiler to vectorise it.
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
  // Copies, so that the compiler keeps them in registers across the loop.
  const WallPlane pl = plane;
  const law::Params lw = lp;
  const double* __restrict coord = pl.axis == 0 ? x : pl.axis == 1 ? y : z;
  double max_overlap = 0;
#if defined(__AVX512F__)
#pragma omp simd reduction(max : max_overlap)
  for (int k = 0; k < n; ++k) {
    const std::int64_t i = idx[k];
    double* sh = shear + 3 * i;
    law::Vec s{sh[0], sh[1], sh[2]};
    const law::Result o = wall_lane<law::Lane, Update>(pl, coord[i], rad[i], m[i],
                                                       {vx[i], vy[i], vz[i]}, {wx[i], wy[i], wz[i]},
                                                       lw, s);
    sh[0] = s.x;
    sh[1] = s.y;
    sh[2] = s.z;
    if (o.touching) {
      fxa[i] += o.fx;
      fya[i] += o.fy;
      fza[i] += o.fz;
      txa[i] -= rad[i] * o.tor1;
      tya[i] -= rad[i] * o.tor2;
      tza[i] -= rad[i] * o.tor3;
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
    // GCC 12 does not vectorise this loop with AVX2 ("no vectype" for the
    // 64-bit index loads), so its lanes run one after another and take the
    // law's Scalar form, which skips what a lane does not need (the same
    // bits as the Lane form).
#pragma omp simd
    for (int l = 0; l < count; ++l) {
      const std::int64_t i = ii[l];
      law::Vec s{s0[l], s1[l], s2[l]};
      const law::Result o = wall_lane<law::Scalar, Update>(pl, coord[i], rad[i], m[i],
                                                         {vx[i], vy[i], vz[i]},
                                                         {wx[i], wy[i], wz[i]}, lw, s);
      s0[l] = s.x, s1[l] = s.y, s2[l] = s.z;
      ofx[l] = o.fx, ofy[l] = o.fy, ofz[l] = o.fz;
      otx[l] = rad[i] * o.tor1, oty[l] = rad[i] * o.tor2, otz[l] = rad[i] * o.tor3;
      ovl[l] = o.overlap;
      touching[l] = o.touching ? 1 : 0;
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
