#pragma once
// The evaluation loop shared by every field: each source (a contact segment
// or a particle) visits only the sample points within the kernel radius of
// its support, and adds weight * values to them.
//
// Parallel and deterministic: the points are split into tiles (blocks of a
// lattice, cells of a point list); one thread owns a tile and adds the
// sources overlapping it in their input order, so every point sums the same
// terms in the same order whatever the thread count.
#include <omp.h>

#if defined(__AVX512F__) || (defined(__AVX2__) && defined(__FMA__))
#include <immintrin.h>
#endif

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "dem/cg/row_interval.hpp"
#include "dem/cg/samples.hpp"

namespace cvd::cg::detail {

// The AVX-512, AVX2 and portable builds of this loop get different names,
// so that the builds of contact_scatter.cpp never share one (ODR).
#if defined(__AVX512F__)
inline namespace avx512 {
#elif defined(__AVX2__) && defined(__FMA__)
inline namespace avx2 {
#else
inline namespace portable {
#endif

inline double dot3(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

inline int thread_count(int requested) { return requested > 0 ? requested : omp_get_max_threads(); }

// Compressed lists: for tile t, items[offset[t] .. offset[t+1]).
struct TileLists {
  std::vector<std::int64_t> offset;
  std::vector<std::int32_t> items;
};

// Bins item ids into tiles given each item's tile range [first, last]
// (first > last: none), keeping the item order within each tile.
template <class RangeFn>
TileLists bin_into_tiles(std::size_t items, std::size_t tiles, RangeFn range) {
  TileLists t;
  t.offset.assign(tiles + 1, 0);
  for (std::size_t s = 0; s < items; ++s) {
    const auto [a, b] = range(s);
    for (long k = a; k <= b; ++k) ++t.offset[static_cast<std::size_t>(k) + 1];
  }
  for (std::size_t k = 0; k < tiles; ++k) t.offset[k + 1] += t.offset[k];
  t.items.resize(static_cast<std::size_t>(t.offset[tiles]));
  std::vector<std::int64_t> fill(t.offset.begin(), t.offset.end() - 1);
  for (std::size_t s = 0; s < items; ++s) {
    const auto [a, b] = range(s);
    for (long k = a; k <= b; ++k) t.items[static_cast<std::size_t>(fill[static_cast<std::size_t>(k)]++)] =
        static_cast<std::int32_t>(s);
  }
  return t;
}

// A row callback from a per-point weight(src, p).
template <class WeightFn>
auto per_point(WeightFn weight) {
  return [weight](const auto& src, const Vec3& p0, const Vec3& step, int count, double* w) {
    for (int i = 0; i < count; ++i)
      w[i] = weight(src, Vec3{p0[0] + i * step[0], p0[1] + i * step[1], p0[2] + i * step[2]});
  };
}

#if defined(__AVX512F__)
#define CVD_CG_ROW9_VECTOR 1
// out[9 i + v] += w[i] values[v], i < count, eight points (nine vectors of
// the contiguous 9-per-point block) at a time: the scalar loop's FMAs in
// the same order per point, so the sums are the same numbers. Set up once
// per source (its value pattern), then add() per row.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12's AVX-512 headers, as in kernel.hpp
class Row9Accumulator {
 public:
  explicit Row9Accumulator(const double* values) {
    alignas(64) static constexpr long long component_of[9][8] = {
        {0, 1, 2, 3, 4, 5, 6, 7}, {8, 0, 1, 2, 3, 4, 5, 6}, {7, 8, 0, 1, 2, 3, 4, 5}, {6, 7, 8, 0, 1, 2, 3, 4},
        {5, 6, 7, 8, 0, 1, 2, 3}, {4, 5, 6, 7, 8, 0, 1, 2}, {3, 4, 5, 6, 7, 8, 0, 1}, {2, 3, 4, 5, 6, 7, 8, 0},
        {1, 2, 3, 4, 5, 6, 7, 8}};
    const __m512d v_lo = _mm512_loadu_pd(values), v_hi = _mm512_set1_pd(values[8]);
    for (int c = 0; c < 9; ++c)
      pattern_[c] = _mm512_permutex2var_pd(v_lo, _mm512_load_si512(component_of[c]), v_hi);
  }
  void add(double* out, const double* w, int count) const {
    alignas(64) static constexpr long long point_of[9][8] = {
        {0, 0, 0, 0, 0, 0, 0, 0}, {0, 1, 1, 1, 1, 1, 1, 1}, {1, 1, 2, 2, 2, 2, 2, 2}, {2, 2, 2, 3, 3, 3, 3, 3},
        {3, 3, 3, 3, 4, 4, 4, 4}, {4, 4, 4, 4, 4, 5, 5, 5}, {5, 5, 5, 5, 5, 5, 6, 6}, {6, 6, 6, 6, 6, 6, 6, 7},
        {7, 7, 7, 7, 7, 7, 7, 7}};
    for (int i = 0; i < count; i += 8) {
      const int n = std::min(8, count - i);
      const __m512d wv = _mm512_maskz_loadu_pd(static_cast<__mmask8>((1u << n) - 1), w + i);
      double* o = out + 9 * static_cast<std::size_t>(i);
      const int doubles = 9 * n;
      for (int c = 0; 8 * c < doubles; ++c) {
        const int left = doubles - 8 * c;
        const __mmask8 m = left >= 8 ? static_cast<__mmask8>(0xff) : static_cast<__mmask8>((1u << left) - 1);
        const __m512d acc = _mm512_maskz_loadu_pd(m, o + 8 * c);
        const __m512d wc = _mm512_permutexvar_pd(_mm512_load_si512(point_of[c]), wv);
        _mm512_mask_storeu_pd(o + 8 * c, m, _mm512_fmadd_pd(wc, pattern_[c], acc));
      }
    }
  }

 private:
  __m512d pattern_[9];
};
#pragma GCC diagnostic pop
#elif defined(__AVX2__) && defined(__FMA__)
#define CVD_CG_ROW9_VECTOR 1
// The same for AVX2: four points (nine 4-wide vectors) at a time; vector c
// holds entries 4c .. 4c+3 of the block, i.e. point (4c + l) / 9 and
// component (4c + l) % 9 in lane l. Masked loads and stores only at a
// row's end (they are slow on some CPUs).
class Row9Accumulator {
 public:
  explicit Row9Accumulator(const double* values) {
    for (int c = 0; c < 9; ++c)
      pattern_[c] = _mm256_setr_pd(values[(4 * c) % 9], values[(4 * c + 1) % 9], values[(4 * c + 2) % 9],
                                   values[(4 * c + 3) % 9]);
  }
  void add(double* out, const double* w, int count) const {
    // 32-bit lane pairs picking each entry's point weight (a double as two
    // floats): entry 4c + l is point (4c + l) / 9.
    struct Picks {
      alignas(32) int at[9][8];
    };
    static constexpr Picks pick = [] {
      Picks p{};
      for (int c = 0; c < 9; ++c)
        for (int l = 0; l < 4; ++l) p.at[c][2 * l] = 2 * ((4 * c + l) / 9), p.at[c][2 * l + 1] = 2 * ((4 * c + l) / 9) + 1;
      return p;
    }();
    const __m256d iota = _mm256_set_pd(3, 2, 1, 0);
    auto first = [&iota](int n) {
      return _mm256_castpd_si256(_mm256_cmp_pd(iota, _mm256_set1_pd(static_cast<double>(n)), _CMP_LT_OQ));
    };
    for (int i = 0; i < count; i += 4) {
      const int n = std::min(4, count - i);
      const __m256d wv = n == 4 ? _mm256_loadu_pd(w + i) : _mm256_maskload_pd(w + i, first(n));
      double* o = out + 9 * static_cast<std::size_t>(i);
      const int doubles = 9 * n;
      for (int c = 0; 4 * c < doubles; ++c) {
        const __m256i spread = _mm256_load_si256(reinterpret_cast<const __m256i*>(pick.at[c]));
        const __m256d wc = _mm256_castps_pd(_mm256_permutevar8x32_ps(_mm256_castpd_ps(wv), spread));
        const int left = doubles - 4 * c;
        if (left >= 4) {
          _mm256_storeu_pd(o + 4 * c, _mm256_fmadd_pd(wc, pattern_[c], _mm256_loadu_pd(o + 4 * c)));
        } else {
          const __m256i m = first(left);
          _mm256_maskstore_pd(o + 4 * c, m, _mm256_fmadd_pd(wc, pattern_[c], _mm256_maskload_pd(o + 4 * c, m)));
        }
      }
    }
  }

 private:
  __m256d pattern_[9];
};
#endif

// Src must provide start (Vec3), end (Vec3; = start for a point source)
// and values (array of nv doubles). row(src, p0, step, count, w) writes the
// weights at p0 + i step (relative to src.start), i < count, into w.
// out has nv entries per sample point (a compile-time count, so that the
// accumulation unrolls) and is added to.
// on_fraction (optional) is called by thread 0 with tiles done / tiles.
// Long: the hot CG scatter; its tile loop, row weights and unrolled accumulation stay in one body so the compiler keeps them in registers and vectorised.
template <std::size_t nv, class Src, class RowFn>
void scatter(const Samples& samples, const std::vector<Src>& sources, double radius, RowFn row_weights,
             std::vector<double>& out, int threads, const std::function<void(double)>& on_fraction = {}) {
  const int nt = thread_count(threads);
  if (samples.structured) {
    const Lattice& L = samples.lattice;
    std::array<Vec3, 3> unit{};
    Vec3 step{};
    for (int a = 0; a < 3; ++a) {
      step[a] = std::sqrt(dot3(L.axis[a], L.axis[a]));
      for (int c = 0; c < 3; ++c) unit[a][c] = L.axis[a][c] / step[a];
    }
    // Index box of each source: points whose projection on every axis lies
    // within radius of the support's projection (exact for orthogonal axes).
    std::vector<std::array<int, 6>> box(sources.size());
    for (std::size_t s = 0; s < sources.size(); ++s) {
      const Vec3& p0 = sources[s].start;
      const Vec3 p1 = sources[s].end;
      auto& bx = box[s];
      for (int a = 0; a < 3; ++a) {
        const double t0 = dot3({p0[0] - L.origin[0], p0[1] - L.origin[1], p0[2] - L.origin[2]}, unit[a]);
        const double t1 = dot3({p1[0] - L.origin[0], p1[1] - L.origin[1], p1[2] - L.origin[2]}, unit[a]);
        const double lo = (std::min(t0, t1) - radius) / step[a], hi = (std::max(t0, t1) + radius) / step[a];
        bx[2 * a] = static_cast<int>(std::max(0.0, std::ceil(lo)));
        bx[2 * a + 1] = static_cast<int>(std::min(static_cast<double>(L.n[a] - 1), std::floor(hi)));
      }
    }
    // Tiles: blocks about one kernel radius on a side, so that one tile's
    // output stays in cache while its sources are added; three radii along
    // the rows where the tile still fits a core's L2 cache (256 KB or more
    // on x86-64 CPUs since 2008): a tile cuts each source's rows, and
    // longer rows cost less set-up per point.
    std::array<int, 3> width{}, nt_axis{};
    for (int a = 0; a < 3; ++a)
      width[a] = L.n[a] > 1 ? std::max(1, static_cast<int>(std::lround(radius / step[a]))) : 1;
    {
      constexpr double l2_bytes = 256 * 1024;
      const double tile_bytes = 8.0 * nv * width[0] * width[1] * width[2];
      if (3 * tile_bytes <= l2_bytes) width[0] = std::min(3 * width[0], std::max(1, L.n[0]));
    }
    for (int a = 0; a < 3; ++a) nt_axis[a] = (L.n[a] + width[a] - 1) / width[a];
    const std::size_t tiles = static_cast<std::size_t>(nt_axis[0]) * nt_axis[1] * nt_axis[2];
    auto empty = [&](const std::array<int, 6>& bx) {
      return bx[0] > bx[1] || bx[2] > bx[3] || bx[4] > bx[5];
    };
    // Compressed tile lists, sources kept in input order within each tile.
    TileLists lists;
    lists.offset.assign(tiles + 1, 0);
    auto for_tiles = [&](const std::array<int, 6>& bx, auto&& visit) {
      for (int c = bx[4] / width[2]; c <= bx[5] / width[2]; ++c)
        for (int b = bx[2] / width[1]; b <= bx[3] / width[1]; ++b)
          for (int a = bx[0] / width[0]; a <= bx[1] / width[0]; ++a)
            visit(static_cast<std::size_t>(a + nt_axis[0] * (b + static_cast<long>(nt_axis[1]) * c)));
    };
    for (std::size_t s = 0; s < sources.size(); ++s)
      if (!empty(box[s])) for_tiles(box[s], [&](std::size_t t) { ++lists.offset[t + 1]; });
    for (std::size_t t = 0; t < tiles; ++t) lists.offset[t + 1] += lists.offset[t];
    lists.items.resize(static_cast<std::size_t>(lists.offset[tiles]));
    {
      std::vector<std::int64_t> fill(lists.offset.begin(), lists.offset.end() - 1);
      for (std::size_t s = 0; s < sources.size(); ++s)
        if (!empty(box[s]))
          for_tiles(box[s], [&](std::size_t t) {
            lists.items[static_cast<std::size_t>(fill[t]++)] = static_cast<std::int32_t>(s);
          });
    }
    const std::size_t n0 = static_cast<std::size_t>(L.n[0]), n01 = n0 * static_cast<std::size_t>(L.n[1]);
    std::atomic<long> tiles_done{0};
#pragma omp parallel num_threads(nt)
    {
    std::vector<double> wrow(static_cast<std::size_t>(L.n[0]));
#pragma omp for schedule(dynamic, 1)
    for (long t = 0; t < static_cast<long>(tiles); ++t) {
      const long ta0 = t % nt_axis[0], ta1 = (t / nt_axis[0]) % nt_axis[1], ta2 = t / (static_cast<long>(nt_axis[0]) * nt_axis[1]);
      const long tile_index[3] = {ta0, ta1, ta2};
      for (auto q = lists.offset[static_cast<std::size_t>(t)]; q < lists.offset[static_cast<std::size_t>(t) + 1]; ++q) {
        const Src& src = sources[static_cast<std::size_t>(lists.items[static_cast<std::size_t>(q)])];
        std::array<int, 6> bx = box[static_cast<std::size_t>(lists.items[static_cast<std::size_t>(q)])];
        for (int a = 0; a < 3; ++a) {
          const int lo = static_cast<int>(tile_index[a]) * width[a];
          bx[2 * a] = std::max(bx[2 * a], lo);
          bx[2 * a + 1] = std::min(bx[2 * a + 1], std::min(lo + width[a], L.n[a]) - 1);
        }
        const Vec3 base{L.origin[0] - src.start[0], L.origin[1] - src.start[1], L.origin[2] - src.start[2]};
        // Every point within radius of the segment lies within radius + half
        // its length of its midpoint: rows that miss that sphere are skipped
        // before the exact (capsule) interval is computed.
        Vec3 mid{}, seg{};
        for (int c = 0; c < 3; ++c) mid[c] = 0.5 * (src.start[c] + src.end[c]) - L.origin[c], seg[c] = src.end[c] - src.start[c];
        const double reach = radius + 0.5 * std::sqrt(dot3(seg, seg));
#if defined(CVD_CG_ROW9_VECTOR)
        // The contact tensor's rows go through the vector accumulator, set
        // up once per source.
        auto make_row9 = [&src] {
          if constexpr (nv == 9) return Row9Accumulator(src.values.data());
          else return 0;
        };
        [[maybe_unused]] const auto row9 = make_row9();
#endif
        const double reach2 = reach * reach;
        const CapsuleRows capsule(L.axis[0], seg, radius);
        const double m1 = dot3(mid, unit[1]), m2 = dot3(mid, unit[2]);
        for (int k = bx[4]; k <= bx[5]; ++k) {
          const double d2 = k * step[2] - m2, rest_k = reach2 - d2 * d2;
          if (rest_k <= 0) continue;
          for (int j = bx[2]; j <= bx[3]; ++j) {
            const double d1 = j * step[1] - m1, rest = rest_k - d1 * d1;
            if (rest <= 0) continue;
            const Vec3 row{base[0] + j * L.axis[1][0] + k * L.axis[2][0],
                            base[1] + j * L.axis[1][1] + k * L.axis[2][1],
                            base[2] + j * L.axis[1][2] + k * L.axis[2][2]};
            // Only the row's points within radius of the segment itself
            // (a fifth of the bounding sphere's lie beyond, at weight 0).
            double t_lo = bx[0], t_hi = bx[1];
            if (!capsule.clip(row, t_lo, t_hi)) continue;
            const int ilo = static_cast<int>(std::ceil(t_lo)), ihi = static_cast<int>(std::floor(t_hi));
            if (ilo > ihi) continue;
            double* o = out.data() + (static_cast<std::size_t>(k) * n01 + static_cast<std::size_t>(j) * n0) * nv;
            const Vec3 first{row[0] + ilo * L.axis[0][0], row[1] + ilo * L.axis[0][1], row[2] + ilo * L.axis[0][2]};
            const int count = ihi - ilo + 1;
            row_weights(src, first, L.axis[0], count, wrow.data());
#if defined(CVD_CG_ROW9_VECTOR)
            if constexpr (nv == 9) {
              row9.add(o + static_cast<std::size_t>(ilo) * nv, wrow.data(), count);
              continue;
            }
#endif
            for (int i = 0; i < count; ++i) {
              const double w = wrow[static_cast<std::size_t>(i)];
              if (w == 0.0) continue;
              double* oi = o + static_cast<std::size_t>(ilo + i) * nv;
              for (std::size_t v = 0; v < nv; ++v) oi[v] += w * src.values[v];
            }
          }
        }
      }
      const long done = ++tiles_done;
      if (on_fraction && omp_get_thread_num() == 0) on_fraction(static_cast<double>(done) / static_cast<double>(tiles));
    }
    }
    return;
  }
  // Vec3 list: cubic cells of side >= radius over the points' bounding box.
  const auto& P = samples.points;
  if (P.empty()) return;
  Vec3 lo = P[0], hi = P[0];
  for (const auto& p : P)
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
  std::array<long, 3> nc{};
  double cell = radius;
  // At most 128 cells per axis: memory stays bounded for sparse clouds.
  for (int a = 0; a < 3; ++a) cell = std::max(cell, (hi[a] - lo[a]) / 128.0);
  for (int a = 0; a < 3; ++a) nc[a] = std::max(1L, static_cast<long>(std::floor((hi[a] - lo[a]) / cell)) + 1);
  auto cell_of = [&](const Vec3& p, int a) {
    return std::clamp(static_cast<long>(std::floor((p[a] - lo[a]) / cell)), 0L, nc[a] - 1);
  };
  const std::size_t cells = static_cast<std::size_t>(nc[0] * nc[1] * nc[2]);
  const TileLists points_in = bin_into_tiles(P.size(), cells, [&](std::size_t i) -> std::pair<long, long> {
    const long c = cell_of(P[i], 0) + nc[0] * (cell_of(P[i], 1) + nc[1] * cell_of(P[i], 2));
    return {c, c};
  });
  // Sources per cell (a source overlapping a block of cells is listed in each).
  std::vector<std::array<long, 6>> cbox(sources.size());
  for (std::size_t s = 0; s < sources.size(); ++s) {
    const Vec3& p0 = sources[s].start;
    const Vec3 p1 = sources[s].end;
    for (int a = 0; a < 3; ++a) {
      const double l = std::min(p0[a], p1[a]) - radius, h = std::max(p0[a], p1[a]) + radius;
      cbox[s][2 * a] = std::max(0L, static_cast<long>(std::floor((l - lo[a]) / cell)));
      cbox[s][2 * a + 1] = std::min(nc[a] - 1, static_cast<long>(std::floor((h - lo[a]) / cell)));
    }
  }
  std::vector<std::int32_t> cell_items;  // flattened per-cell source lists
  std::vector<std::int64_t> cell_offset(cells + 1, 0);
  {
    std::vector<std::vector<std::int32_t>> per(cells);
    for (std::size_t s = 0; s < sources.size(); ++s) {
      const auto& b = cbox[s];
      for (long z = b[4]; z <= b[5]; ++z)
        for (long y = b[2]; y <= b[3]; ++y)
          for (long x = b[0]; x <= b[1]; ++x) {
            const std::size_t c = static_cast<std::size_t>(x + nc[0] * (y + nc[1] * z));
            if (points_in.offset[c + 1] > points_in.offset[c]) per[c].push_back(static_cast<std::int32_t>(s));
          }
    }
    for (std::size_t c = 0; c < cells; ++c) cell_offset[c + 1] = cell_offset[c] + static_cast<std::int64_t>(per[c].size());
    cell_items.reserve(static_cast<std::size_t>(cell_offset[cells]));
    for (auto& v : per) cell_items.insert(cell_items.end(), v.begin(), v.end());
  }
#pragma omp parallel for schedule(dynamic, 1) num_threads(nt)
  for (long c = 0; c < static_cast<long>(cells); ++c) {
    const std::size_t cu = static_cast<std::size_t>(c);
    for (auto q = cell_offset[cu]; q < cell_offset[cu + 1]; ++q) {
      const Src& src = sources[static_cast<std::size_t>(cell_items[static_cast<std::size_t>(q)])];
      for (auto r = points_in.offset[cu]; r < points_in.offset[cu + 1]; ++r) {
        const std::size_t i = static_cast<std::size_t>(points_in.items[static_cast<std::size_t>(r)]);
        const Vec3 p{P[i][0] - src.start[0], P[i][1] - src.start[1], P[i][2] - src.start[2]};
        double w = 0;
        row_weights(src, p, Vec3{0, 0, 0}, 1, &w);
        if (w == 0.0) continue;
        double* oi = out.data() + i * nv;
        for (std::size_t v = 0; v < nv; ++v) oi[v] += w * src.values[v];
      }
    }
  }
}

}  // inline namespace
}  // namespace cvd::cg::detail
