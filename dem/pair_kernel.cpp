#include "dem/pair_kernel.hpp"

#include <algorithm>
#include <cstdint>
#include <stdexcept>

namespace cvd::dem {

namespace detail {
// The variants (pair_kernel_body.hpp); the AVX2 and AVX-512 ones exist only
// when CMake built them (CVD_DEM_AVX2, CVD_DEM_AVX512).
#define CVD_DEM_KERNEL_DECLARE(name)                                                     \
  double name(const Particles&, const BodyRecords&, PairBlocks&, const law::Params&, bool, bool, \
              int, int, const ForceArrays&);
CVD_DEM_KERNEL_DECLARE(pair_kernel_portable)
CVD_DEM_KERNEL_DECLARE(pair_kernel_avx2)
CVD_DEM_KERNEL_DECLARE(pair_kernel_avx512)
#undef CVD_DEM_KERNEL_DECLARE
bool initial_integrate_portable(Particles&, BodyRecords&, const NeighbourList&, double, double, int,
                                int);
bool initial_integrate_avx2(Particles&, BodyRecords&, const NeighbourList&, double, double, int,
                            int);
bool initial_integrate_avx512(Particles&, BodyRecords&, const NeighbourList&, double, double, int,
                              int);
void final_integrate_portable(Particles&, double, int, int);
void final_integrate_avx2(Particles&, double, int, int);
void final_integrate_avx512(Particles&, double, int, int);
double wall_kernel_avx2(Particles&, WallList&, const law::Params&, const WallPlane&, bool, const int*,
                        int);
double wall_kernel_avx512(Particles&, WallList&, const law::Params&, const WallPlane&, bool,
                          const int*, int);
}  // namespace detail

bool kernel_route_available(KernelRoute r) {
  switch (r) {
    case KernelRoute::automatic:
    case KernelRoute::portable:
      return true;
    case KernelRoute::avx2:
#if defined(CVD_DEM_AVX2_VARIANT)
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
      return false;
#endif
    case KernelRoute::avx512:
#if defined(CVD_DEM_AVX512_VARIANT)
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
             __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw");
#else
      return false;
#endif
  }
  return false;
}

KernelRoute resolve_kernel_route(KernelRoute r) {
  if (r != KernelRoute::automatic) {
    if (!kernel_route_available(r))
      throw std::invalid_argument(std::string("DEM kernel route ") + kernel_route_name(r) +
                                  " is not built or not supported by this CPU");
    return r;
  }
  for (KernelRoute best : {KernelRoute::avx512, KernelRoute::avx2})
    if (kernel_route_available(best)) return best;
  return KernelRoute::portable;
}

const char* kernel_route_name(KernelRoute r) {
  switch (r) {
    case KernelRoute::automatic: return "automatic";
    case KernelRoute::portable: return "portable";
    case KernelRoute::avx2: return "avx2";
    case KernelRoute::avx512: return "avx512";
  }
  return "?";
}

namespace {
constexpr int L = PairBlocks::lanes;
// Index of component c of the entry at position q = lanes * slot + lane.
inline std::size_t shear_index(int q, int c) {
  return static_cast<std::size_t>(q / L) * 3 * L + static_cast<std::size_t>(c * L + q % L);
}
}  // namespace

void PairBlocks::build(const PairList& half, int particle_count) {
  const int np = particle_count;
  particles = np;
  const int nb = (np + L - 1) / L;
  slot_begin.assign(static_cast<std::size_t>(nb) + 1, 0);
  for (int b = 0; b < nb; ++b) {
    int slots = 0;
    for (int i = L * b; i < std::min(np, L * b + L); ++i)
      slots = std::max(slots, half.offset[i + 1] - half.offset[i]);
    slot_begin[b + 1] = slot_begin[b] + slots;
  }
  const std::size_t total = static_cast<std::size_t>(L) * slot_begin[nb];
  // Padding: each lane points at its own particle (the last one beyond the end).
  nbr.resize(total);
  for (int b = 0; b < nb; ++b)
    for (int s = slot_begin[b]; s < slot_begin[b + 1]; ++s)
      for (int l = 0; l < L; ++l) nbr[static_cast<std::size_t>(L) * s + l] = std::min(L * b + l, np - 1);
  position.resize(half.pairs());
  rev_offset.assign(static_cast<std::size_t>(np) + 1, 0);
  for (int i = 0; i < np; ++i)
    for (int e = half.offset[i]; e < half.offset[i + 1]; ++e) {
      const int j = half.j[e];
      position[e] = (slot_begin[i / L] + (e - half.offset[i])) * L + i % L;
      nbr[position[e]] = j;
      ++rev_offset[j + 1];
    }
  for (int i = 0; i < np; ++i) rev_offset[i + 1] += rev_offset[i];
  // Reverse entries in list order (ascending i for each j).
  rev_share.resize(half.pairs());
  std::vector<int> fill(rev_offset.begin(), rev_offset.end() - 1);
  for (int i = 0; i < np; ++i)
    for (int e = half.offset[i]; e < half.offset[i + 1]; ++e)
      rev_share[fill[half.j[e]]++] = (position[e] / L) * 6 * L + position[e] % L;
  rev_first.assign(static_cast<std::size_t>(nb), np);
  for (int i = 0; i < np; ++i)
    for (int e = half.offset[i]; e < half.offset[i + 1]; ++e) {
      int& first = rev_first[half.j[e] / L];
      first = std::min(first, i);
    }
  shear.assign(3 * total, 0.0);
  j_side.assign(6 * total, 0.0);
}

void PairBlocks::load_history(const PairList& half) {
  const int n = static_cast<int>(half.pairs());
  for (int e = 0; e < n; ++e)
    for (int c = 0; c < 3; ++c)
      shear[shear_index(position[e], c)] = half.shear[3 * static_cast<std::size_t>(e) + c];
}

void PairBlocks::store_history(PairList& half) const {
  const int n = static_cast<int>(half.pairs());
  for (int e = 0; e < n; ++e)
    for (int c = 0; c < 3; ++c)
      half.shear[3 * static_cast<std::size_t>(e) + c] = shear[shear_index(position[e], c)];
}

namespace {

using Kernel = double (*)(const Particles&, const BodyRecords&, PairBlocks&, const law::Params&,
                          bool, bool, int, int, const ForceArrays&);

Kernel kernel_of(KernelRoute route) {
#if defined(CVD_DEM_AVX512_VARIANT)
  if (route == KernelRoute::avx512) return detail::pair_kernel_avx512;
#endif
#if defined(CVD_DEM_AVX2_VARIANT)
  if (route == KernelRoute::avx2) return detail::pair_kernel_avx2;
#endif
  (void)route;
  return detail::pair_kernel_portable;
}

// Subtracts the j-side shares of particles [begin, end).
void j_side_forces(const PairBlocks& pb, int begin, int end, const ForceArrays& out) {
  const double* js = pb.j_side.data();
  for (int j = begin; j < end; ++j) {
    double f[6] = {out.fx[j], out.fy[j], out.fz[j], out.tx[j], out.ty[j], out.tz[j]};
    for (int k = pb.rev_offset[j]; k < pb.rev_offset[j + 1]; ++k) {
      const double* e = js + pb.rev_share[k];
      for (int c = 0; c < 6; ++c) f[c] -= e[c * L];
    }
    out.fx[j] = f[0], out.fy[j] = f[1], out.fz[j] = f[2];
    out.tx[j] = f[3], out.ty[j] = f[4], out.tz[j] = f[5];
  }
}

}  // namespace

double pair_blocks_forces(KernelRoute route, const Particles& p, const BodyRecords& rec,
                          PairBlocks& pb, const law::Params& lp, bool update, bool uniform,
                          int b0, int b1, const ForceArrays& out) {
  const Kernel kernel = kernel_of(route);
  double max_overlap = 0;
  for (int b = b0; b < b1; ++b) {
    max_overlap = std::max(max_overlap, kernel(p, rec, pb, lp, update, uniform, b, b + 1, out));
    // A block's reverse entries come from i < j, so from blocks up to itself:
    // done now if they all lie in this range.
    if (pb.rev_first[b] >= L * b0) j_side_forces(pb, L * b, std::min(pb.particles, L * b + L), out);
  }
  return max_overlap;
}

void remaining_j_side_forces(const PairBlocks& pb, int b0, int b1, const ForceArrays& out) {
  for (int b = b0; b < b1; ++b)
    if (pb.rev_first[b] < L * b0) j_side_forces(pb, L * b, std::min(pb.particles, L * b + L), out);
}

double body_blocks_forces(KernelRoute route, Particles& p, NeighbourList& nl, const ForceField& ff,
                          bool update, int begin, int end) {
  using WallKernel = double (*)(Particles&, WallList&, const law::Params&, const WallPlane&, bool, const int*, int);
  WallKernel wall_kernel = nullptr;
#if defined(CVD_DEM_AVX512_VARIANT)
  if (route == KernelRoute::avx512) wall_kernel = detail::wall_kernel_avx512;
#endif
#if defined(CVD_DEM_AVX2_VARIANT)
  if (route == KernelRoute::avx2) wall_kernel = detail::wall_kernel_avx2;
#endif
  if (!wall_kernel) return body_forces(p, nl, ff, update, begin, end);
  // Each wall over its listed particles in [begin, end), in wall order,
  // then gravity and the load: per particle the additions of body_forces.
  double max_overlap = 0;
  for (int w = 0; w < wall_count; ++w) {
    WallList& wl = nl.walls()[w];
    const auto lo = std::lower_bound(wl.near.begin(), wl.near.end(), begin);
    const auto hi = std::lower_bound(lo, wl.near.end(), end);
    if (lo == hi) continue;
    max_overlap = std::max(max_overlap, wall_kernel(p, wl, ff.wall[w], ff.planes[w], update, &*lo,
                                                    static_cast<int>(hi - lo)));
  }
  gravity_and_load(p, ff.gravity, begin, end);
  return max_overlap;
}

bool initial_integrate_blocks(KernelRoute route, Particles& p, BodyRecords& records,
                              const NeighbourList& nl, double trigger, double dt, int begin,
                              int end) {
#if defined(CVD_DEM_AVX512_VARIANT)
  if (route == KernelRoute::avx512)
    return detail::initial_integrate_avx512(p, records, nl, trigger, dt, begin, end);
#endif
#if defined(CVD_DEM_AVX2_VARIANT)
  if (route == KernelRoute::avx2)
    return detail::initial_integrate_avx2(p, records, nl, trigger, dt, begin, end);
#endif
  (void)route;
  return detail::initial_integrate_portable(p, records, nl, trigger, dt, begin, end);
}

void final_integrate_blocks(KernelRoute route, Particles& p, double dt, int begin, int end) {
#if defined(CVD_DEM_AVX512_VARIANT)
  if (route == KernelRoute::avx512) return detail::final_integrate_avx512(p, dt, begin, end);
#endif
#if defined(CVD_DEM_AVX2_VARIANT)
  if (route == KernelRoute::avx2) return detail::final_integrate_avx2(p, dt, begin, end);
#endif
  (void)route;
  detail::final_integrate_portable(p, dt, begin, end);
}

bool uniform_spheres(const Particles& p) {
  const std::size_t n = p.size();
  bool uniform = true;
  for (std::size_t i = 0; i < n; ++i)
    uniform &= (p.mass[i] == p.mass[0]) & (p.radius[i] == p.radius[0]);
  return uniform;
}

}  // namespace cvd::dem
