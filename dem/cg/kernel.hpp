#pragma once
// The coarse-graining kernel of docs/model.md §6 and its line integral.
//
//   phi(R) = exp(-|R|^2 / w^2) / (pi^(3/2) w^3)     (w = omega; std. deviation w/sqrt 2)
//
// truncated at |R| < cutoff * w and renormalised by its mass inside that
// sphere, M (dem/cg/gaussian_kernel.hpp, the one definition of the kernel's
// normalisations), so that it still integrates to one. The point term (mass, kinetic) and the line term
// (contact stress) use the same truncated kernel: the line integral covers
// exactly the part of the branch that lies inside the cutoff sphere.
#include <algorithm>
#include <array>
#include <cmath>

#include "common/vec3.hpp"
#include "dem/cg/erfc_table.hpp"

// The vector routes: AVX-512 F and DQ (64-bit integer conversions), or
// AVX2 with FMA (4 lanes; masks as compare results and blends).
#if defined(__AVX512F__) && defined(__AVX512DQ__)
#define CVD_CG_AVX512 1
#include <immintrin.h>
#elif defined(__AVX2__) && defined(__FMA__)
#define CVD_CG_AVX2 1
#include <immintrin.h>
#endif

namespace cvd::cg {

struct Kernel {
  double omega = 1;   // w [d]
  double cutoff = 3;  // c = cutoff * w
  double radius = 3;  // c [d]
  double radius2 = 9;
  double inv_w = 1;             // 1 / w
  double inv_w2 = 1;            // 1 / w^2
  double point_norm = 0;        // 1 / (pi^(3/2) w^3 M): gaussian::norm_3d
  double line_norm = 0;         // 1 / (2 pi w^2 M): gaussian::line_norm
  double mass_inside = 1;       // M: gaussian::mass_inside_sphere
};

Kernel make_kernel(double omega, double cutoff);

// phi_c(R), the truncated, renormalised kernel.
double point_weight(const Kernel& k, const Vec3& R);

// psi = integral over s in [0,1] of phi_c(p + s b) ds: the line term of a
// contact whose branch b runs from the particle centre x_i (p = r - x_i) to
// x_i - b. Closed form (complete the square in s):
//   |p + s b|^2 = h^2 + w^2 u(s)^2,  u(s) = (|b|^2 s + p.b) / (|b| w),
//   psi = exp(-h^2/w^2) [erf(u_b) - erf(u_a)] / (2 pi w^2 |b| M),
// where [s_a, s_b] is the part of [0,1] inside the cutoff sphere (roots of a
// quadratic, taken in the cancellation-free form). Guards: equal-sign u's use
// erfc differences (far field, no cancellation of erf's near 1); a short
// interval (|b|(s_b - s_a) < 1e-3 w, including b -> 0) uses the Taylor series
// of the erf difference about the midpoint, whose leading term is the point
// limit (s_b - s_a) phi_c(p + s_m b).
double line_weight(const Kernel& k, const Vec3& p, const Vec3& b);

// A branch with what the line integral needs of it, computed once per contact.
struct Branch {
  Branch() = default;
  explicit Branch(const Vec3& v)
      : b(v), A(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]), L(std::sqrt(A)), inv_L(L > 0 ? 1.0 / L : 0.0),
        inv_A(A > 0 ? 1.0 / A : 0.0) {}
  Vec3 b{};
  double A = 0;      // |b|^2
  double L = 0;      // |b|
  double inv_L = 0;  // 1/|b| (0 for a zero branch)
  double inv_A = 0;  // 1/|b|^2
};

inline Branch make_branch(const Vec3& b) { return Branch(b); }

namespace detail {

// erf(ub) - erf(ua), ua < ub, from erfc only: no cancellation of two erf's
// near +-1 when both arguments have one sign (the far field).
inline double erf_difference(double ua, double ub) {
  const ErfcTable& erfc = erfc_table();
  if (ua >= 0) return erfc(ua) - erfc(ub);
  if (ub <= 0) return erfc(-ub) - erfc(-ua);
  return 2.0 - erfc(-ua) - erfc(ub);
}

// Below this |b|(s_b - s_a)/w the erf difference is taken from its series.
inline constexpr double short_interval = 1e-3;

}  // namespace detail

namespace detail {

// The line term given B = p.b, C = |p|^2 and, for the long-interval case,
// E = exp(-h^2/w^2) with h the distance from the point to the branch's line
// (a callable, so that a caller who has it cheaper can hand it in).
template <class ExpFactor>
inline double line_weight_core(const Kernel& k, const Vec3& p, const Branch& br, double B, double C,
                               ExpFactor&& exp_h2) {
  const Vec3& b = br.b;
  const double A = br.A;
  const double c2 = k.radius2;
  // Part of s in [0,1] with A s^2 + 2 B s + C < c^2. The ball is convex, so
  // both ends inside means the whole segment is inside.
  double sa = 0, sb = 1;
  const double C1 = C + 2 * B + A;  // |p + b|^2
  if (!(C < c2 && C1 < c2)) {
    // Both ends outside and the closest point of the line beyond an end
    // (B >= 0: before s = 0; B + A <= 0: after s = 1): nothing inside.
    if (C >= c2 && C1 >= c2 && (B >= 0 || B + A <= 0)) return 0.0;
    const double disc = B * B - A * (C - c2);
    if (A <= 0 || disc <= 0) return 0.0;
    const double q = -(B + std::copysign(std::sqrt(disc), B));  // roots q/A and (C-c^2)/q
    if (q == 0) return 0.0;
    const double r1 = q / A, r2 = (C - c2) / q;
    sa = std::max(0.0, std::min(r1, r2));
    sb = std::min(1.0, std::max(r1, r2));
    if (!(sb > sa)) return 0.0;
  }
  const double inv_w = k.inv_w;
  const double delta = br.L * (sb - sa) * inv_w;  // u_b - u_a
  if (delta < short_interval) {
    // erf(m + d/2) - erf(m - d/2) = (2/sqrt pi) e^{-m^2} d
    //   [1 + (4m^2 - 2) d^2/24 + (16m^4 - 48m^2 + 12) d^4/1920 + O(d^6)]
    const double sm = 0.5 * (sa + sb);
    const Vec3 R{p[0] + sm * b[0], p[1] + sm * b[1], p[2] + sm * b[2]};
    const double m = (A * sm + B) * br.inv_L * inv_w;
    const double m2 = m * m, d2 = delta * delta;
    const double series =
        1.0 + (4 * m2 - 2) * d2 / 24.0 + (16 * m2 * m2 - 48 * m2 + 12) * d2 * d2 / 1920.0;
    return (sb - sa) * k.point_norm * std::exp(-(R[0] * R[0] + R[1] * R[1] + R[2] * R[2]) * k.inv_w2) * series;
  }
  const double scale = br.inv_L * inv_w;
  const double ua = (A * sa + B) * scale, ub = (A * sb + B) * scale;
  return k.line_norm * exp_h2() * erf_difference(ua, ub) * br.inv_L;
}

}  // namespace detail

// The line term for a precomputed branch (the evaluation loops' form).
inline double line_weight(const Kernel& k, const Vec3& p, const Branch& br) {
  const Vec3& b = br.b;
  const double B = p[0] * b[0] + p[1] * b[1] + p[2] * b[2];
  const double C = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
  // Squared distance to the line, h^2 = C - B^2/A: its rounding (eps C) is
  // an absolute error of exp(-h^2/w^2) of the same order, harmless.
  return detail::line_weight_core(k, p, br, B, C, [&] {
    return std::exp(-std::max(0.0, C - B * B * br.inv_A) * k.inv_w2);
  });
}

namespace detail {

#if defined(CVD_CG_AVX512) || defined(CVD_CG_AVX2)
// 1/n!, n = 0..13: the Taylor polynomial of exp8 and exp4.
inline constexpr double exp_taylor[14] = {1.0,          1.0,           1.0 / 2,         1.0 / 6,
                                          1.0 / 24,     1.0 / 120,     1.0 / 720,       1.0 / 5040,
                                          1.0 / 40320,  1.0 / 362880,  1.0 / 3628800,   1.0 / 39916800,
                                          1.0 / 479001600, 1.0 / 6227020800.0};
#endif

#if defined(CVD_CG_AVX512)
// GCC 12's AVX-512 headers trip -Wmaybe-uninitialized on their own
// _mm512_undefined_pd(): silenced here only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// Its own namespace, as the AVX2 lanes below have theirs: the two builds of
// contact_scatter.cpp never share a definition (ODR).
inline namespace avx512 {

// exp(x) of eight arguments, x >= -700 (clamped there: results below
// 1e-304 are taken as that): x = k ln2 + r, |r| <= ln2/2, Cody-Waite
// reduction with ln2 in two parts, Taylor polynomial of degree 13
// (remainder (ln2/2)^14/14! = 4e-18 relative), times 2^k by vscalefpd.
// Agrees with libm's exp to a few ulp (tests/cg: the row form against the
// point form, which uses libm).
inline __m512d exp8(__m512d x) {
  const __m512d xc = _mm512_max_pd(x, _mm512_set1_pd(-700.0));
  const __m512d kf = _mm512_roundscale_pd(_mm512_mul_pd(xc, _mm512_set1_pd(1.4426950408889634074)),
                                          _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  __m512d r = _mm512_fnmadd_pd(kf, _mm512_set1_pd(6.93147180369123816490e-01), xc);
  r = _mm512_fnmadd_pd(kf, _mm512_set1_pd(1.90821492927058770002e-10), r);
  __m512d p = _mm512_set1_pd(exp_taylor[13]);
  for (int n = 12; n >= 0; --n) p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(exp_taylor[n]));
  return _mm512_scalef_pd(p, kf);
}

// Eight lanes of AVX-512, as the row passes below use them: one mask bit
// per lane, masked loads and stores, and erfc from ErfcWide's coefficients
// (degree 17, 16 cells) gathered by permutes.
struct Lanes {
  static constexpr int width = 8;
  using V = __m512d;
  using M = __mmask8;
  static V set1(double x) { return _mm512_set1_pd(x); }
  static V iota() { return _mm512_set_pd(7, 6, 5, 4, 3, 2, 1, 0); }
  static V add(V a, V b) { return _mm512_add_pd(a, b); }
  static V sub(V a, V b) { return _mm512_sub_pd(a, b); }
  static V mul(V a, V b) { return _mm512_mul_pd(a, b); }
  static V div(V a, V b) { return _mm512_div_pd(a, b); }
  static V fmadd(V a, V b, V c) { return _mm512_fmadd_pd(a, b, c); }    // a b + c
  static V fnmadd(V a, V b, V c) { return _mm512_fnmadd_pd(a, b, c); }  // c - a b
  static V min(V a, V b) { return _mm512_min_pd(a, b); }
  static V max(V a, V b) { return _mm512_max_pd(a, b); }
  static V sqrt(V a) { return _mm512_sqrt_pd(a); }
  static V bit_and(V a, V b) { return _mm512_and_pd(a, b); }
  static V bit_or(V a, V b) { return _mm512_or_pd(a, b); }
  static V bit_xor(V a, V b) { return _mm512_xor_pd(a, b); }
  static V bit_andnot(V a, V b) { return _mm512_andnot_pd(a, b); }  // ~a & b
  static V exp(V x) { return exp8(x); }
  static M lt(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ); }
  static M le(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_LE_OQ); }
  static M gt(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_GT_OQ); }
  static M ge(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_GE_OQ); }
  static M ne(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_NEQ_OQ); }
  static M mask_and(M a, M b) { return a & b; }
  static M mask_or(M a, M b) { return a | b; }
  static M no_lanes() { return 0; }
  static M first_lanes(int n) { return n >= 8 ? static_cast<M>(0xff) : static_cast<M>((1u << n) - 1); }
  static bool all(M m) { return m == 0xff; }
  static bool any(M m) { return m != 0; }
  static V select(M m, V if_set, V if_clear) { return _mm512_mask_blend_pd(m, if_clear, if_set); }
  static V zero_unless(M m, V a) { return _mm512_maskz_mov_pd(m, a); }
  static V load_first(const double* p, int n) { return _mm512_maskz_loadu_pd(first_lanes(n), p); }
  static void store_first(double* p, int n, V v) { _mm512_mask_storeu_pd(p, first_lanes(n), v); }

  // erfc of eight arguments in [0, u_max) (clamped into it: lanes past the
  // row's end or off the sphere may hold anything, NaN included; their
  // values are masked off): the cell's coefficients by permutes.
  struct Erfc {
    static constexpr double u_max = ErfcWide::u_max;
    const double* coef = erfc_wide().coefficients();
    const V inv_width = set1(1.0 / ErfcWide::width), width = set1(ErfcWide::width), half = set1(0.5);
    const __m512i last = _mm512_set1_epi64(ErfcWide::cells - 1), first = _mm512_setzero_si512();
    V operator()(V x) const {
      const __m512i c = _mm512_max_epi64(_mm512_min_epi64(_mm512_cvttpd_epi64(_mm512_mul_pd(x, inv_width)), last), first);
      const V t = _mm512_sub_pd(x, _mm512_mul_pd(_mm512_add_pd(_mm512_cvtepi64_pd(c), half), width));
      auto k = [&](int n) {
        return _mm512_permutex2var_pd(_mm512_loadu_pd(coef + 16 * n), c, _mm512_loadu_pd(coef + 16 * n + 8));
      };
      const V t2 = _mm512_mul_pd(t, t), t4 = _mm512_mul_pd(t2, t2), t8 = _mm512_mul_pd(t4, t4);
      V q[9];
      for (int j = 0; j < 9; ++j) q[j] = _mm512_fmadd_pd(k(2 * j + 1), t, k(2 * j));
      const V r0 = _mm512_fmadd_pd(q[1], t2, q[0]), r1 = _mm512_fmadd_pd(q[3], t2, q[2]);
      const V r2 = _mm512_fmadd_pd(q[5], t2, q[4]), r3 = _mm512_fmadd_pd(q[7], t2, q[6]);
      const V s0 = _mm512_fmadd_pd(r1, t4, r0), s1 = _mm512_fmadd_pd(r3, t4, r2);
      return _mm512_fmadd_pd(q[8], _mm512_mul_pd(t8, t8), _mm512_fmadd_pd(s1, t8, s0));
    }
  };
};
}  // namespace avx512
#endif

#if defined(CVD_CG_AVX2)
inline namespace avx2 {

// exp(x) of four arguments, as exp8 (the same reduction and polynomial, so
// the same numbers), x clamped to [-700, 700]; 2^k is built in the exponent
// field (k + 1023 << 52: AVX2 has no vscalefpd), exact since every 2^k here
// is a normal number.
inline __m256d exp4(__m256d x) {
  const __m256d xc = _mm256_min_pd(_mm256_max_pd(x, _mm256_set1_pd(-700.0)), _mm256_set1_pd(700.0));
  const __m256d kf = _mm256_round_pd(_mm256_mul_pd(xc, _mm256_set1_pd(1.4426950408889634074)),
                                     _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  __m256d r = _mm256_fnmadd_pd(kf, _mm256_set1_pd(6.93147180369123816490e-01), xc);
  r = _mm256_fnmadd_pd(kf, _mm256_set1_pd(1.90821492927058770002e-10), r);
  __m256d p = _mm256_set1_pd(exp_taylor[13]);
  for (int n = 12; n >= 0; --n) p = _mm256_fmadd_pd(p, r, _mm256_set1_pd(exp_taylor[n]));
  const __m256i k = _mm256_cvtepi32_epi64(_mm256_cvtpd_epi32(kf));
  const __m256i two_k = _mm256_slli_epi64(_mm256_add_epi64(k, _mm256_set1_epi64x(1023)), 52);
  return _mm256_mul_pd(p, _mm256_castsi256_pd(two_k));
}

// Four lanes of AVX2: masks are compare results (all ones or all zeros per
// lane) and blends (blendv(a, b, m) = m ? b : a); masked loads and stores
// only for a row's last points (they are slow on some CPUs); erfc from
// ErfcTable's rows (degree 8, half the loads of ErfcWide's degree 17), so
// that arguments up to ErfcTable::u_max = 4.5 stay on the vector route.
struct Lanes {
  static constexpr int width = 4;
  using V = __m256d;
  using M = __m256d;
  static V set1(double x) { return _mm256_set1_pd(x); }
  static V iota() { return _mm256_set_pd(3, 2, 1, 0); }
  static V add(V a, V b) { return _mm256_add_pd(a, b); }
  static V sub(V a, V b) { return _mm256_sub_pd(a, b); }
  static V mul(V a, V b) { return _mm256_mul_pd(a, b); }
  static V div(V a, V b) { return _mm256_div_pd(a, b); }
  static V fmadd(V a, V b, V c) { return _mm256_fmadd_pd(a, b, c); }    // a b + c
  static V fnmadd(V a, V b, V c) { return _mm256_fnmadd_pd(a, b, c); }  // c - a b
  static V min(V a, V b) { return _mm256_min_pd(a, b); }
  static V max(V a, V b) { return _mm256_max_pd(a, b); }
  static V sqrt(V a) { return _mm256_sqrt_pd(a); }
  static V bit_and(V a, V b) { return _mm256_and_pd(a, b); }
  static V bit_or(V a, V b) { return _mm256_or_pd(a, b); }
  static V bit_xor(V a, V b) { return _mm256_xor_pd(a, b); }
  static V bit_andnot(V a, V b) { return _mm256_andnot_pd(a, b); }  // ~a & b
  static V exp(V x) { return exp4(x); }
  static M lt(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
  static M le(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_LE_OQ); }
  static M gt(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_GT_OQ); }
  static M ge(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_GE_OQ); }
  static M ne(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_NEQ_OQ); }
  static M mask_and(M a, M b) { return _mm256_and_pd(a, b); }
  static M mask_or(M a, M b) { return _mm256_or_pd(a, b); }
  static M no_lanes() { return _mm256_setzero_pd(); }
  static M first_lanes(int n) { return _mm256_cmp_pd(iota(), set1(static_cast<double>(n)), _CMP_LT_OQ); }
  static bool all(M m) { return _mm256_movemask_pd(m) == 0xF; }
  static bool any(M m) { return _mm256_movemask_pd(m) != 0; }
  static V select(M m, V if_set, V if_clear) { return _mm256_blendv_pd(if_clear, if_set, m); }
  static V zero_unless(M m, V a) { return _mm256_and_pd(m, a); }
  static V load_first(const double* p, int n) {
    return n >= 4 ? _mm256_loadu_pd(p) : _mm256_maskload_pd(p, _mm256_castpd_si256(first_lanes(n)));
  }
  static void store_first(double* p, int n, V v) {
    if (n >= 4)
      _mm256_storeu_pd(p, v);
    else
      _mm256_maskstore_pd(p, _mm256_castpd_si256(first_lanes(n)), v);
  }

  // erfc of four arguments in [0, u_max) by ErfcTable's polynomials
  // (clamped as Lanes of AVX-512: a NaN lane converts to INT_MIN and is
  // clamped to cell 0; masked off later). Each lane's cell row is loaded
  // whole and the four rows are transposed, 4 x 4 blocks, into coefficient
  // vectors; then ErfcTable's Estrin scheme.
  struct Erfc {
    static constexpr double u_max = ErfcTable::u_max;
    static constexpr int row = ErfcTable::row_width;
    const double* rows = erfc_table().cell_rows();
    const V cells = set1(ErfcTable::cells_per_unit), cell = set1(1.0 / ErfcTable::cells_per_unit), half = set1(0.5);
    const __m128i last = _mm_set1_epi32(ErfcTable::cells - 1), first = _mm_setzero_si128();
    V operator()(V x) const {
      const __m128i c = _mm_max_epi32(_mm_min_epi32(_mm256_cvttpd_epi32(_mm256_mul_pd(x, cells)), last), first);
      const V t = _mm256_sub_pd(x, _mm256_mul_pd(_mm256_add_pd(_mm256_cvtepi32_pd(c), half), cell));
      const double* r[4] = {rows + row * _mm_extract_epi32(c, 0), rows + row * _mm_extract_epi32(c, 1),
                            rows + row * _mm_extract_epi32(c, 2), rows + row * _mm_extract_epi32(c, 3)};
      V kc[row];
      for (int n = 0; n < row; n += 4) {
        const V a = _mm256_load_pd(r[0] + n), b = _mm256_load_pd(r[1] + n);
        const V e = _mm256_load_pd(r[2] + n), f = _mm256_load_pd(r[3] + n);
        const V t0 = _mm256_unpacklo_pd(a, b), t1 = _mm256_unpackhi_pd(a, b);
        const V t2 = _mm256_unpacklo_pd(e, f), t3 = _mm256_unpackhi_pd(e, f);
        kc[n] = _mm256_permute2f128_pd(t0, t2, 0x20);
        kc[n + 1] = _mm256_permute2f128_pd(t1, t3, 0x20);
        kc[n + 2] = _mm256_permute2f128_pd(t0, t2, 0x31);
        kc[n + 3] = _mm256_permute2f128_pd(t1, t3, 0x31);
      }
      const V t2 = _mm256_mul_pd(t, t), t4 = _mm256_mul_pd(t2, t2);
      const V p01 = _mm256_fmadd_pd(kc[1], t, kc[0]), p23 = _mm256_fmadd_pd(kc[3], t, kc[2]);
      const V p45 = _mm256_fmadd_pd(kc[5], t, kc[4]), p67 = _mm256_fmadd_pd(kc[7], t, kc[6]);
      const V low = _mm256_fmadd_pd(p23, t2, p01), high = _mm256_fmadd_pd(p67, t2, p45);
      return _mm256_fmadd_pd(kc[8], _mm256_mul_pd(t4, t4), _mm256_fmadd_pd(high, t4, low));
    }
  };
};
}  // namespace avx2
#endif

#if defined(CVD_CG_AVX512) || defined(CVD_CG_AVX2)
// Pass 1 of line_weights_row, n = Lanes::width points at a time:
// E_i = exp(-h_i^2/w^2), h_i^2 = max(0, h_0^2 + beta i + alpha i^2), for
// lane j at i = n m + j advanced block to block as E_{i+n} = E_i R_i,
// R_{i+n} = R_i exp(-2 n^2 alpha/w^2) (R_i = exp(-(n beta + alpha (2 n i +
// n^2))/w^2)); both seeded by Lanes::exp at the row's start and every 64
// points.
template <class L>
inline void row_gaussian(double h2_0, double beta, double alpha, double inv_w2, int count, double* w) {
  using V = typename L::V;
  constexpr double n = L::width;
  const V iota = L::iota();
  const V Q = L::set1(std::exp(-(2 * n * n) * alpha * inv_w2));
  const V vbeta = L::set1(beta), valpha = L::set1(alpha), vh2 = L::set1(h2_0);
  const V vminus_inv_w2 = L::set1(-inv_w2);
  V E = L::set1(0), R = L::set1(0);
  for (int i = 0; i < count; i += L::width) {
    if ((i & 63) == 0) {
      const V di = L::add(L::set1(i), iota);
      const V h2 = L::max(L::set1(0), L::fmadd(di, L::fmadd(di, valpha, vbeta), vh2));
      E = L::exp(L::mul(h2, vminus_inv_w2));
      const V g = L::fmadd(valpha, L::fmadd(di, L::set1(2 * n), L::set1(n * n)), L::mul(vbeta, L::set1(n)));
      R = L::exp(L::mul(g, vminus_inv_w2));
    }
    L::store_first(w + i, count - i, E);
    E = L::mul(E, R);
    R = L::mul(R, Q);
  }
}

// Pass 2 of line_weights_row, Lanes::width points at a time (see there):
// line_weight_core's long-interval case branch-free, with Lanes::Erfc for
// the erf difference. Writes -1 where a point needs the scalar route (a
// short interval, or an argument at or past Lanes::Erfc::u_max); returns
// whether any does.
// Long: one vector kernel; split, its registers would spill across calls.
template <class L>
inline bool row_pass2(int count, double B0, double dB, double C0, double dC, double s2, double A, double inv_A,
                      double c2, double scale, double L_inv_w, double norm, double* w) {
  using V = typename L::V;
  using M = typename L::M;
  const typename L::Erfc erfc;
  const V zero = L::set1(0), one = L::set1(1.0), two = L::set1(2.0);
  const V vA = L::set1(A), vinvA = L::set1(inv_A), vc2 = L::set1(c2);
  const V vB0 = L::set1(B0), vdB = L::set1(dB), vC0 = L::set1(C0);
  const V vdC = L::set1(dC), vs2 = L::set1(s2), vscale = L::set1(scale);
  const V vLw = L::set1(L_inv_w), vnorm = L::set1(norm);
  const V vshort = L::set1(short_interval), vumax = L::set1(L::Erfc::u_max);
  const V minus1 = L::set1(-1.0), sign = L::set1(-0.0);
  const V iota = L::iota();
  M special = L::no_lanes();
  for (int i = 0; i < count; i += L::width) {
    const M lanes = L::first_lanes(count - i);
    const V di = L::add(L::set1(i), iota);
    const V B = L::fmadd(di, vdB, vB0);
    const V C = L::fmadd(di, L::fmadd(di, vs2, vdC), vC0);
    const V C1 = L::add(L::fmadd(two, B, C), vA);
    const M in0 = L::lt(C, vc2), in1 = L::lt(C1, vc2);
    V sa = zero, sb = one;
    M hit = lanes;
    // Both ends inside the sphere in every lane (most points near a
    // contact): the interval is [0, 1] and the roots are not needed; the
    // general branch gives these lanes the same numbers.
    if (!L::all(L::mask_and(lanes, L::mask_and(in0, in1)))) {
      const V Cm = L::sub(C, vc2);
      const V disc = L::fnmadd(vA, Cm, L::mul(B, B));
      const V sq = L::sqrt(L::max(disc, zero));
      const V q = L::bit_xor(L::add(B, L::bit_or(sq, L::bit_and(B, sign))), sign);  // -(B + copysign(sq, B))
      const V r1 = L::mul(q, vinvA), r2 = L::div(Cm, q);
      const V rlo = L::min(r1, r2), rhi = L::max(r1, r2);
      sa = L::select(in0, zero, L::max(zero, rlo));
      sb = L::select(in1, one, L::min(one, rhi));
      const M crossing = L::mask_and(L::mask_and(L::gt(disc, zero), L::ne(q, zero)), L::gt(sb, sa));
      hit = L::mask_and(lanes, L::mask_or(L::mask_and(in0, in1), crossing));
    }
    const V ua = L::mul(L::fmadd(vA, sa, B), vscale);
    const V ub = L::mul(L::fmadd(vA, sb, B), vscale);
    const V aa = L::bit_andnot(sign, ua), ab = L::bit_andnot(sign, ub);
    const M scalar =
        L::mask_and(hit, L::mask_or(L::lt(L::mul(vLw, L::sub(sb, sa)), vshort), L::ge(L::max(aa, ab), vumax)));
    special = L::mask_or(special, scalar);
    const V ea = erfc(L::min(aa, vumax)), eb = erfc(L::min(ab, vumax));
    V diff = L::sub(L::sub(two, ea), eb);
    diff = L::select(L::le(ub, zero), L::sub(eb, ea), diff);
    diff = L::select(L::ge(ua, zero), L::sub(ea, eb), diff);
    const V E = L::load_first(w + i, count - i);
    const V value = L::zero_unless(hit, L::mul(L::mul(vnorm, E), diff));
    L::store_first(w + i, count - i, L::select(scalar, minus1, value));
  }
  return L::any(special);
}
#endif
#if defined(CVD_CG_AVX512)
#pragma GCC diagnostic pop
#endif

}  // namespace detail

// The AVX-512, AVX2 and portable row forms get different names, so that the
// two builds of contact_scatter.cpp never share one (ODR).
#if defined(CVD_CG_AVX512)
inline namespace row_avx512 {
#elif defined(CVD_CG_AVX2)
inline namespace row_avx2 {
#else
inline namespace row_portable {
#endif

// The line term at the points p0 + i step, i in [0, count), into w[i]: the
// numbers of line_weight to a few 1e-14. Pass 1 always; passes 2 and 3
// where the TU targets AVX-512 or AVX2 (contact_scatter_avx512.cpp,
// contact_scatter_avx2.cpp; 8 or 4 points at a time), else the
// scalar core (line_weight_core) per point with pass 1's E_i:
//  1. exp(-h^2/w^2) advanced along the row as a Gaussian in i
//     (h_i^2 = h_0^2 + beta i + alpha i^2, so E_{i+1} = E_i G_i,
//     G_{i+1} = G_i exp(-2 alpha/w^2)): two products per point instead of an
//     exp, reseeded every 64 points to bound the rounding (rows are meant to
//     start within reach of the branch, as the scatter's do);
//  2. per point, branch-free, eight (AVX-512) or four (AVX2) points at a time: the interval inside
//     the cutoff sphere (an end inside is taken as is, as in
//     line_weight_core; otherwise the
//     cancellation-free roots, clipped to [0, 1]), the erf difference from
//     ErfcWide with the sign cases as selects, and the weight (0 where
//     the line misses the sphere or the interval is empty);
//  3. the rare points that need the scalar route (a short interval, whose
//     erf difference comes from its series, or an argument beyond ErfcWide,
//     |u| >= 3.5: only with a cutoff above 3.5 omega) are recomputed by
//     line_weight_core, flagged in pass 2.
inline void line_weights_row(const Kernel& k, const Vec3& p0, const Vec3& step, int count, const Branch& br,
                             double* w) {
  const Vec3& b = br.b;
  const double B0 = p0[0] * b[0] + p0[1] * b[1] + p0[2] * b[2];
  const double dB = step[0] * b[0] + step[1] * b[1] + step[2] * b[2];
  const double C0 = p0[0] * p0[0] + p0[1] * p0[1] + p0[2] * p0[2];
  const double dC = 2 * (p0[0] * step[0] + p0[1] * step[1] + p0[2] * step[2]);
  const double s2 = step[0] * step[0] + step[1] * step[1] + step[2] * step[2];
  const double inv_A = br.inv_A;
  const double alpha = s2 - dB * dB * inv_A;             // |step_perp|^2
  const double beta = dC - 2 * B0 * dB * inv_A;          // 2 p0_perp . step_perp
  const double h2_0 = C0 - B0 * B0 * inv_A;
  // Pass 1: E_i into w.
#if defined(CVD_CG_AVX512) || defined(CVD_CG_AVX2)
  detail::row_gaussian<detail::Lanes>(h2_0, beta, alpha, k.inv_w2, count, w);
#else
  {
    const double Q = std::exp(-2 * alpha * k.inv_w2);
    double E = 0, G = 0;
    for (int i = 0; i < count; ++i) {
      const double di = i;
      if ((i & 63) == 0 || E < 1e-200) {  // reseed; also where E lost its precision
        E = std::exp(-std::max(0.0, h2_0 + di * (beta + di * alpha)) * k.inv_w2);
        G = std::exp(-(beta + alpha * (2 * di + 1)) * k.inv_w2);
      }
      w[i] = E;
      E *= G;
      G *= Q;
    }
  }
#endif
#if defined(CVD_CG_AVX512) || defined(CVD_CG_AVX2)
  if (br.A > 0) {
    // Pass 2, then pass 3 for the flagged points.
    const double scale = br.inv_L * k.inv_w, L_inv_w = br.L * k.inv_w, norm = k.line_norm * br.inv_L;
    const bool flagged = detail::row_pass2<detail::Lanes>(count, B0, dB, C0, dC, s2, br.A, inv_A, k.radius2, scale, L_inv_w,
                                           norm, w);
    if (!flagged) return;
    for (int i = 0; i < count; ++i) {
      if (!(w[i] < 0.0)) continue;
      const Vec3 p{p0[0] + i * step[0], p0[1] + i * step[1], p0[2] + i * step[2]};
      w[i] = line_weight(k, p, br);
    }
    return;
  }
#endif
  // Portable build (and a zero branch): the scalar core per point, with E_i.
  for (int i = 0; i < count; ++i) {
    const double di = i;
    const Vec3 p{p0[0] + di * step[0], p0[1] + di * step[1], p0[2] + di * step[2]};
    const double B = B0 + di * dB, C = C0 + di * (dC + di * s2);
    const double e = w[i];
    w[i] = detail::line_weight_core(k, p, br, B, C, [e] { return e; });
  }
}

}  // inline namespace

}  // namespace cvd::cg
