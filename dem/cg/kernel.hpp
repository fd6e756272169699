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

#if defined(CVD_CG_AVX512)
// GCC 12's AVX-512 headers trip -Wmaybe-uninitialized on their own
// _mm512_undefined_pd(): silenced here only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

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
  // Horner from 1/13! down to 1.
  static constexpr double inv_fact[14] = {1.0,
                                          1.0,
                                          1.0 / 2,
                                          1.0 / 6,
                                          1.0 / 24,
                                          1.0 / 120,
                                          1.0 / 720,
                                          1.0 / 5040,
                                          1.0 / 40320,
                                          1.0 / 362880,
                                          1.0 / 3628800,
                                          1.0 / 39916800,
                                          1.0 / 479001600,
                                          1.0 / 6227020800.0};
  __m512d p = _mm512_set1_pd(inv_fact[13]);
  for (int n = 12; n >= 0; --n) p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(inv_fact[n]));
  return _mm512_scalef_pd(p, kf);
}

// Pass 1 of line_weights_row, eight lanes: E_i = exp(-h_i^2/w^2),
// h_i^2 = max(0, h_0^2 + beta i + alpha i^2), for lane j at i = 8m + j
// advanced block to block as E_{i+8} = E_i R_i, R_{i+8} = R_i exp(-128 alpha/w^2)
// (R_i = exp(-(8 beta + alpha (16 i + 64))/w^2)); both seeded by exp8 at
// the row's start and every 64 points.
inline void row_gaussian_avx512(double h2_0, double beta, double alpha, double inv_w2, int count, double* w) {
  const __m512d iota = _mm512_set_pd(7, 6, 5, 4, 3, 2, 1, 0);
  const __m512d Q8 = _mm512_set1_pd(std::exp(-128 * alpha * inv_w2));
  const __m512d vbeta = _mm512_set1_pd(beta), valpha = _mm512_set1_pd(alpha), vh2 = _mm512_set1_pd(h2_0);
  const __m512d vminus_inv_w2 = _mm512_set1_pd(-inv_w2);
  __m512d E = _mm512_setzero_pd(), R = _mm512_setzero_pd();
  for (int i = 0; i < count; i += 8) {
    if ((i & 63) == 0) {
      const __m512d di = _mm512_add_pd(_mm512_set1_pd(i), iota);
      const __m512d h2 =
          _mm512_max_pd(_mm512_setzero_pd(), _mm512_fmadd_pd(di, _mm512_fmadd_pd(di, valpha, vbeta), vh2));
      E = exp8(_mm512_mul_pd(h2, vminus_inv_w2));
      // 8 beta + alpha (16 i + 64)
      const __m512d g = _mm512_fmadd_pd(valpha, _mm512_fmadd_pd(di, _mm512_set1_pd(16.0), _mm512_set1_pd(64.0)),
                                        _mm512_mul_pd(vbeta, _mm512_set1_pd(8.0)));
      R = exp8(_mm512_mul_pd(g, vminus_inv_w2));
    }
    const int n = count - i;
    const __mmask8 lanes = n >= 8 ? static_cast<__mmask8>(0xff) : static_cast<__mmask8>((1u << n) - 1);
    _mm512_mask_storeu_pd(w + i, lanes, E);
    E = _mm512_mul_pd(E, R);
    R = _mm512_mul_pd(R, Q8);
  }
}

// Pass 2 of line_weights_row, eight points at a time (see there). Writes
// -1 where a point needs the scalar route; returns whether any does.
inline bool row_pass2_avx512(const double* coef, int count, double B0, double dB, double C0, double dC,
                             double s2, double A, double inv_A, double c2, double scale, double L_inv_w,
                             double norm, double* w) {
  const __m512d zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0), two = _mm512_set1_pd(2.0);
  const __m512d vA = _mm512_set1_pd(A), vinvA = _mm512_set1_pd(inv_A), vc2 = _mm512_set1_pd(c2);
  const __m512d vB0 = _mm512_set1_pd(B0), vdB = _mm512_set1_pd(dB), vC0 = _mm512_set1_pd(C0);
  const __m512d vdC = _mm512_set1_pd(dC), vs2 = _mm512_set1_pd(s2), vscale = _mm512_set1_pd(scale);
  const __m512d vLw = _mm512_set1_pd(L_inv_w), vnorm = _mm512_set1_pd(norm);
  const __m512d vshort = _mm512_set1_pd(short_interval), vumax = _mm512_set1_pd(ErfcWide::u_max);
  const __m512d half = _mm512_set1_pd(0.5), minus1 = _mm512_set1_pd(-1.0);
  const __m512d sign = _mm512_set1_pd(-0.0);
  const __m512d iota = _mm512_set_pd(7, 6, 5, 4, 3, 2, 1, 0);
  __mmask8 special = 0;
  // erfc of eight arguments in [0, ErfcWide::u_max) (clamped into it: lanes
  // past the row's end or off the sphere may hold anything, NaN included;
  // their values are masked off): the cell's coefficients by permutes.
  const __m512d vinvwidth = _mm512_set1_pd(1.0 / ErfcWide::width), vwidth = _mm512_set1_pd(ErfcWide::width);
  const __m512i last = _mm512_set1_epi64(ErfcWide::cells - 1), first = _mm512_setzero_si512();
  auto erfc8 = [&](__m512d x) {
    const __m512i c = _mm512_max_epi64(_mm512_min_epi64(_mm512_cvttpd_epi64(_mm512_mul_pd(x, vinvwidth)), last), first);
    const __m512d t = _mm512_sub_pd(x, _mm512_mul_pd(_mm512_add_pd(_mm512_cvtepi64_pd(c), half), vwidth));
    auto k = [&](int n) {
      return _mm512_permutex2var_pd(_mm512_loadu_pd(coef + 16 * n), c, _mm512_loadu_pd(coef + 16 * n + 8));
    };
    const __m512d t2 = _mm512_mul_pd(t, t), t4 = _mm512_mul_pd(t2, t2), t8 = _mm512_mul_pd(t4, t4);
    __m512d q[9];
    for (int j = 0; j < 9; ++j) q[j] = _mm512_fmadd_pd(k(2 * j + 1), t, k(2 * j));
    const __m512d r0 = _mm512_fmadd_pd(q[1], t2, q[0]), r1 = _mm512_fmadd_pd(q[3], t2, q[2]);
    const __m512d r2 = _mm512_fmadd_pd(q[5], t2, q[4]), r3 = _mm512_fmadd_pd(q[7], t2, q[6]);
    const __m512d s0 = _mm512_fmadd_pd(r1, t4, r0), s1 = _mm512_fmadd_pd(r3, t4, r2);
    return _mm512_fmadd_pd(q[8], _mm512_mul_pd(t8, t8), _mm512_fmadd_pd(s1, t8, s0));
  };
  for (int i = 0; i < count; i += 8) {
    const __mmask8 lanes = count - i >= 8 ? __mmask8(0xff) : __mmask8((1u << (count - i)) - 1);
    const __m512d di = _mm512_add_pd(_mm512_set1_pd(i), iota);
    const __m512d B = _mm512_fmadd_pd(di, vdB, vB0);
    const __m512d C = _mm512_fmadd_pd(di, _mm512_fmadd_pd(di, vs2, vdC), vC0);
    const __m512d C1 = _mm512_add_pd(_mm512_fmadd_pd(two, B, C), vA);
    const __m512d Cm = _mm512_sub_pd(C, vc2);
    const __m512d disc = _mm512_fnmadd_pd(vA, Cm, _mm512_mul_pd(B, B));
    const __m512d sq = _mm512_sqrt_pd(_mm512_max_pd(disc, zero));
    const __m512d q = _mm512_xor_pd(_mm512_add_pd(B, _mm512_or_pd(sq, _mm512_and_pd(B, sign))), sign);
    const __m512d r1 = _mm512_mul_pd(q, vinvA), r2 = _mm512_div_pd(Cm, q);
    const __m512d rlo = _mm512_min_pd(r1, r2), rhi = _mm512_max_pd(r1, r2);
    const __mmask8 in0 = _mm512_cmp_pd_mask(C, vc2, _CMP_LT_OQ), in1 = _mm512_cmp_pd_mask(C1, vc2, _CMP_LT_OQ);
    const __m512d sa = _mm512_mask_blend_pd(in0, _mm512_max_pd(zero, rlo), zero);
    const __m512d sb = _mm512_mask_blend_pd(in1, _mm512_min_pd(one, rhi), one);
    const __mmask8 hit =
        lanes & ((in0 & in1) | (_mm512_cmp_pd_mask(disc, zero, _CMP_GT_OQ) & _mm512_cmp_pd_mask(q, zero, _CMP_NEQ_OQ) &
                                _mm512_cmp_pd_mask(sb, sa, _CMP_GT_OQ)));
    const __m512d ua = _mm512_mul_pd(_mm512_fmadd_pd(vA, sa, B), vscale);
    const __m512d ub = _mm512_mul_pd(_mm512_fmadd_pd(vA, sb, B), vscale);
    const __m512d aa = _mm512_andnot_pd(sign, ua), ab = _mm512_andnot_pd(sign, ub);
    const __mmask8 scalar =
        hit & (_mm512_cmp_pd_mask(_mm512_mul_pd(vLw, _mm512_sub_pd(sb, sa)), vshort, _CMP_LT_OQ) |
               _mm512_cmp_pd_mask(_mm512_max_pd(aa, ab), vumax, _CMP_GE_OQ));
    special |= scalar;
    const __m512d ea = erfc8(_mm512_min_pd(aa, vumax)), eb = erfc8(_mm512_min_pd(ab, vumax));
    const __mmask8 ua_pos = _mm512_cmp_pd_mask(ua, zero, _CMP_GE_OQ), ub_neg = _mm512_cmp_pd_mask(ub, zero, _CMP_LE_OQ);
    __m512d diff = _mm512_sub_pd(_mm512_sub_pd(two, ea), eb);
    diff = _mm512_mask_blend_pd(ub_neg, diff, _mm512_sub_pd(eb, ea));
    diff = _mm512_mask_blend_pd(ua_pos, diff, _mm512_sub_pd(ea, eb));
    const __m512d E = _mm512_maskz_loadu_pd(lanes, w + i);
    __m512d value = _mm512_maskz_mov_pd(hit, _mm512_mul_pd(_mm512_mul_pd(vnorm, E), diff));
    value = _mm512_mask_blend_pd(scalar, value, minus1);
    _mm512_mask_storeu_pd(w + i, lanes, value);
  }
  return special != 0;
}
#pragma GCC diagnostic pop
#endif

#if defined(CVD_CG_AVX2)
// exp(x) of four arguments, as exp8 above (the same reduction and
// polynomial, so the same numbers), x clamped to [-700, 700]; 2^k is built
// in the exponent field (k + 1023 << 52: AVX2 has no vscalefpd), exact
// since every 2^k here is a normal number.
inline __m256d exp4(__m256d x) {
  const __m256d xc = _mm256_min_pd(_mm256_max_pd(x, _mm256_set1_pd(-700.0)), _mm256_set1_pd(700.0));
  const __m256d kf = _mm256_round_pd(_mm256_mul_pd(xc, _mm256_set1_pd(1.4426950408889634074)),
                                     _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  __m256d r = _mm256_fnmadd_pd(kf, _mm256_set1_pd(6.93147180369123816490e-01), xc);
  r = _mm256_fnmadd_pd(kf, _mm256_set1_pd(1.90821492927058770002e-10), r);
  static constexpr double inv_fact[14] = {1.0,           1.0,           1.0 / 2,         1.0 / 6,
                                          1.0 / 24,      1.0 / 120,     1.0 / 720,       1.0 / 5040,
                                          1.0 / 40320,   1.0 / 362880,  1.0 / 3628800,   1.0 / 39916800,
                                          1.0 / 479001600, 1.0 / 6227020800.0};
  __m256d p = _mm256_set1_pd(inv_fact[13]);
  for (int n = 12; n >= 0; --n) p = _mm256_fmadd_pd(p, r, _mm256_set1_pd(inv_fact[n]));
  const __m256i k = _mm256_cvtepi32_epi64(_mm256_cvtpd_epi32(kf));
  const __m256i two_k = _mm256_slli_epi64(_mm256_add_epi64(k, _mm256_set1_epi64x(1023)), 52);
  return _mm256_mul_pd(p, _mm256_castsi256_pd(two_k));
}

// Lanes [0, n) of four as an all-ones mask (n may exceed 4).
inline __m256d first_lanes4(int n) {
  return _mm256_cmp_pd(_mm256_set_pd(3, 2, 1, 0), _mm256_set1_pd(static_cast<double>(n)), _CMP_LT_OQ);
}

// Pass 1 of line_weights_row, four lanes: row_gaussian_avx512 with blocks
// of four (E_{i+4} = E_i R_i, R_{i+4} = R_i exp(-32 alpha/w^2),
// R_i = exp(-(4 beta + alpha (8 i + 16))/w^2)), reseeded every 64 points.
inline void row_gaussian_avx2(double h2_0, double beta, double alpha, double inv_w2, int count, double* w) {
  const __m256d iota = _mm256_set_pd(3, 2, 1, 0);
  const __m256d Q4 = _mm256_set1_pd(std::exp(-32 * alpha * inv_w2));
  const __m256d vbeta = _mm256_set1_pd(beta), valpha = _mm256_set1_pd(alpha), vh2 = _mm256_set1_pd(h2_0);
  const __m256d vminus_inv_w2 = _mm256_set1_pd(-inv_w2);
  __m256d E = _mm256_setzero_pd(), R = _mm256_setzero_pd();
  for (int i = 0; i < count; i += 4) {
    if ((i & 63) == 0) {
      const __m256d di = _mm256_add_pd(_mm256_set1_pd(i), iota);
      const __m256d h2 =
          _mm256_max_pd(_mm256_setzero_pd(), _mm256_fmadd_pd(di, _mm256_fmadd_pd(di, valpha, vbeta), vh2));
      E = exp4(_mm256_mul_pd(h2, vminus_inv_w2));
      // 4 beta + alpha (8 i + 16)
      const __m256d g = _mm256_fmadd_pd(valpha, _mm256_fmadd_pd(di, _mm256_set1_pd(8.0), _mm256_set1_pd(16.0)),
                                        _mm256_mul_pd(vbeta, _mm256_set1_pd(4.0)));
      R = exp4(_mm256_mul_pd(g, vminus_inv_w2));
    }
    if (count - i >= 4)
      _mm256_storeu_pd(w + i, E);
    else
      _mm256_maskstore_pd(w + i, _mm256_castpd_si256(first_lanes4(count - i)), E);
    E = _mm256_mul_pd(E, R);
    R = _mm256_mul_pd(R, Q4);
  }
}

// Pass 2 of line_weights_row, four points at a time: row_pass2_avx512's
// operations with compare masks and blends (blendv(a, b, m) = m ? b : a),
// and erfc from ErfcTable's rows (ErfcTable::cell_rows: degree 8, half the
// loads of ErfcWide's degree 17), so arguments up to ErfcTable::u_max = 4.5
// stay on the vector route.
// Long: an AVX2 intrinsics kernel; split, its registers would spill across calls.
inline bool row_pass2_avx2(int count, double B0, double dB, double C0, double dC, double s2,
                           double A, double inv_A, double c2, double scale, double L_inv_w, double norm,
                           double* w) {
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0), two = _mm256_set1_pd(2.0);
  const __m256d vA = _mm256_set1_pd(A), vinvA = _mm256_set1_pd(inv_A), vc2 = _mm256_set1_pd(c2);
  const __m256d vB0 = _mm256_set1_pd(B0), vdB = _mm256_set1_pd(dB), vC0 = _mm256_set1_pd(C0);
  const __m256d vdC = _mm256_set1_pd(dC), vs2 = _mm256_set1_pd(s2), vscale = _mm256_set1_pd(scale);
  const __m256d vLw = _mm256_set1_pd(L_inv_w), vnorm = _mm256_set1_pd(norm);
  const __m256d vshort = _mm256_set1_pd(short_interval), vumax = _mm256_set1_pd(ErfcTable::u_max);
  const __m256d half = _mm256_set1_pd(0.5), minus1 = _mm256_set1_pd(-1.0);
  const __m256d sign = _mm256_set1_pd(-0.0);
  const __m256d iota = _mm256_set_pd(3, 2, 1, 0);
  __m256d special = zero;
  // erfc of four arguments in [0, ErfcTable::u_max) by ErfcTable's
  // polynomials (clamped as in erfc8: a NaN lane converts to INT_MIN and is
  // clamped to cell 0; masked off later). Each lane's cell row is loaded
  // whole and the four rows are transposed, 4 x 4 blocks, into coefficient
  // vectors; then in_range's Estrin scheme.
  const double* rows = erfc_table().cell_rows();
  constexpr int row = ErfcTable::row_width;
  const __m256d vcells = _mm256_set1_pd(ErfcTable::cells_per_unit), vcell = _mm256_set1_pd(1.0 / ErfcTable::cells_per_unit);
  const __m128i last = _mm_set1_epi32(ErfcTable::cells - 1), first = _mm_setzero_si128();
  auto erfc4 = [&](__m256d x) {
    const __m128i c = _mm_max_epi32(_mm_min_epi32(_mm256_cvttpd_epi32(_mm256_mul_pd(x, vcells)), last), first);
    const __m256d t = _mm256_sub_pd(x, _mm256_mul_pd(_mm256_add_pd(_mm256_cvtepi32_pd(c), half), vcell));
    const double* r[4] = {rows + row * _mm_extract_epi32(c, 0), rows + row * _mm_extract_epi32(c, 1),
                          rows + row * _mm_extract_epi32(c, 2), rows + row * _mm_extract_epi32(c, 3)};
    __m256d kc[row];
    for (int n = 0; n < row; n += 4) {
      const __m256d a = _mm256_load_pd(r[0] + n), b = _mm256_load_pd(r[1] + n);
      const __m256d e = _mm256_load_pd(r[2] + n), f = _mm256_load_pd(r[3] + n);
      const __m256d t0 = _mm256_unpacklo_pd(a, b), t1 = _mm256_unpackhi_pd(a, b);
      const __m256d t2 = _mm256_unpacklo_pd(e, f), t3 = _mm256_unpackhi_pd(e, f);
      kc[n] = _mm256_permute2f128_pd(t0, t2, 0x20);
      kc[n + 1] = _mm256_permute2f128_pd(t1, t3, 0x20);
      kc[n + 2] = _mm256_permute2f128_pd(t0, t2, 0x31);
      kc[n + 3] = _mm256_permute2f128_pd(t1, t3, 0x31);
    }
    const __m256d t2 = _mm256_mul_pd(t, t), t4 = _mm256_mul_pd(t2, t2);
    const __m256d p01 = _mm256_fmadd_pd(kc[1], t, kc[0]), p23 = _mm256_fmadd_pd(kc[3], t, kc[2]);
    const __m256d p45 = _mm256_fmadd_pd(kc[5], t, kc[4]), p67 = _mm256_fmadd_pd(kc[7], t, kc[6]);
    const __m256d low = _mm256_fmadd_pd(p23, t2, p01), high = _mm256_fmadd_pd(p67, t2, p45);
    return _mm256_fmadd_pd(kc[8], _mm256_mul_pd(t4, t4), _mm256_fmadd_pd(high, t4, low));
  };
  for (int i = 0; i < count; i += 4) {
    const __m256d lanes = first_lanes4(count - i);
    const __m256d di = _mm256_add_pd(_mm256_set1_pd(i), iota);
    const __m256d B = _mm256_fmadd_pd(di, vdB, vB0);
    const __m256d C = _mm256_fmadd_pd(di, _mm256_fmadd_pd(di, vs2, vdC), vC0);
    const __m256d C1 = _mm256_add_pd(_mm256_fmadd_pd(two, B, C), vA);
    const __m256d in0 = _mm256_cmp_pd(C, vc2, _CMP_LT_OQ), in1 = _mm256_cmp_pd(C1, vc2, _CMP_LT_OQ);
    __m256d sa = zero, sb = one, hit = lanes;
    // Both ends inside the sphere in all four lanes (most points near a
    // contact): the interval is [0, 1] and the roots are not needed; the
    // general branch gives these lanes the same numbers.
    if (_mm256_movemask_pd(_mm256_and_pd(lanes, _mm256_and_pd(in0, in1))) != 0xF) {
      const __m256d Cm = _mm256_sub_pd(C, vc2);
      const __m256d disc = _mm256_fnmadd_pd(vA, Cm, _mm256_mul_pd(B, B));
      const __m256d sq = _mm256_sqrt_pd(_mm256_max_pd(disc, zero));
      const __m256d q = _mm256_xor_pd(_mm256_add_pd(B, _mm256_or_pd(sq, _mm256_and_pd(B, sign))), sign);
      const __m256d r1 = _mm256_mul_pd(q, vinvA), r2 = _mm256_div_pd(Cm, q);
      const __m256d rlo = _mm256_min_pd(r1, r2), rhi = _mm256_max_pd(r1, r2);
      sa = _mm256_blendv_pd(_mm256_max_pd(zero, rlo), zero, in0);
      sb = _mm256_blendv_pd(_mm256_min_pd(one, rhi), one, in1);
      const __m256d crossing = _mm256_and_pd(
          _mm256_and_pd(_mm256_cmp_pd(disc, zero, _CMP_GT_OQ), _mm256_cmp_pd(q, zero, _CMP_NEQ_OQ)),
          _mm256_cmp_pd(sb, sa, _CMP_GT_OQ));
      hit = _mm256_and_pd(lanes, _mm256_or_pd(_mm256_and_pd(in0, in1), crossing));
    }
    const __m256d ua = _mm256_mul_pd(_mm256_fmadd_pd(vA, sa, B), vscale);
    const __m256d ub = _mm256_mul_pd(_mm256_fmadd_pd(vA, sb, B), vscale);
    const __m256d aa = _mm256_andnot_pd(sign, ua), ab = _mm256_andnot_pd(sign, ub);
    const __m256d scalar =
        _mm256_and_pd(hit, _mm256_or_pd(_mm256_cmp_pd(_mm256_mul_pd(vLw, _mm256_sub_pd(sb, sa)), vshort, _CMP_LT_OQ),
                                        _mm256_cmp_pd(_mm256_max_pd(aa, ab), vumax, _CMP_GE_OQ)));
    special = _mm256_or_pd(special, scalar);
    const __m256d ea = erfc4(_mm256_min_pd(aa, vumax)), eb = erfc4(_mm256_min_pd(ab, vumax));
    const __m256d ua_pos = _mm256_cmp_pd(ua, zero, _CMP_GE_OQ), ub_neg = _mm256_cmp_pd(ub, zero, _CMP_LE_OQ);
    __m256d diff = _mm256_sub_pd(_mm256_sub_pd(two, ea), eb);
    diff = _mm256_blendv_pd(diff, _mm256_sub_pd(eb, ea), ub_neg);
    diff = _mm256_blendv_pd(diff, _mm256_sub_pd(ea, eb), ua_pos);
    // Masked loads and stores only for the row's last points (they are
    // slow on some CPUs).
    const bool whole = count - i >= 4;
    const __m256i store = _mm256_castpd_si256(lanes);
    const __m256d E = whole ? _mm256_loadu_pd(w + i) : _mm256_maskload_pd(w + i, store);
    __m256d value = _mm256_and_pd(hit, _mm256_mul_pd(_mm256_mul_pd(vnorm, E), diff));
    value = _mm256_blendv_pd(value, minus1, scalar);
    if (whole)
      _mm256_storeu_pd(w + i, value);
    else
      _mm256_maskstore_pd(w + i, store, value);
  }
  return _mm256_movemask_pd(special) != 0;
}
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
//  2. per point, branch-free, eight points at a time: the interval inside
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
#if defined(CVD_CG_AVX512)
  detail::row_gaussian_avx512(h2_0, beta, alpha, k.inv_w2, count, w);
#elif defined(CVD_CG_AVX2)
  detail::row_gaussian_avx2(h2_0, beta, alpha, k.inv_w2, count, w);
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
#if defined(CVD_CG_AVX512)
    const bool flagged = detail::row_pass2_avx512(erfc_wide().coefficients(), count, B0, dB, C0, dC, s2, br.A,
                                                  inv_A, k.radius2, scale, L_inv_w, norm, w);
#else
    const bool flagged = detail::row_pass2_avx2(count, B0, dB, C0, dC, s2, br.A, inv_A, k.radius2, scale, L_inv_w,
                                                norm, w);
#endif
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
