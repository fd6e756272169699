#pragma once
// The pair loop of the time step, on the half list laid out for vector code.
//
// Particles sit in blocks of 8 consecutive indices, one per vector lane; a
// block's half-list entries (pairs i < j) are in slots, slot k holding every
// lane's k-th neighbour. So a lane loads its own particle's data contiguous
// with the other lanes', sums the pair's force on i in a register, and
// writes the force on j into the slot's j-side buffer; the owner of j adds
// those in afterwards, in the order of its reverse list (j_side_forces).
// The neighbours' data come from a packed copy of each particle's position,
// velocity and spin (8 doubles, one cache line: BodyRecords), which the
// vector routes read with 8 loads and an in-register transpose instead of
// 9 gathers (gathers were half the loop's time on this CPU).
//
// The canonical store stays the half list (PairList: shear[3 e]) that the
// neighbour list builds and carries across rebuilds and that checkpoints
// and the static routes read and write; the engine copies the histories in
// (load_history) and out (store_history) around its runs.
#include <cstdint>
#include <vector>

#include "dem/contact_law.hpp"
#include "dem/forces.hpp"
#include "dem/neighbour_list.hpp"
#include "dem/particles.hpp"

namespace cvd::dem {

// The compiled variants of the kernel: the same source built for the
// baseline instruction set (lanes one by one), for AVX2 + FMA and for
// AVX-512 (8 lanes at once, branch-free: two 4-wide registers per value on
// AVX2, one 8-wide on AVX-512), picked at run time by what the CPU has
// (`automatic`: the widest available). All evaluate the one contact law of
// contact_law.hpp (law::pair_contact, law::wall_contact; law::Scalar lanes
// on the baseline, law::Lane on the vector builds) with separate multiplies
// and adds (-ffp-contract=off) and IEEE division and square root, so they
// give the same bits. The AVX2 build needs -fno-trapping-math: without
// AVX-512's masks GCC if-converts the lane loop's selects only when it may
// evaluate both arms (which changes no value, only which FP flags might be
// raised).
enum class KernelRoute { automatic, portable, avx2, avx512 };
bool kernel_route_available(KernelRoute r);  // compiled in and supported by this CPU
KernelRoute resolve_kernel_route(KernelRoute r);  // automatic -> the best available
const char* kernel_route_name(KernelRoute r);

// The first 64-byte boundary at or after p (within a buffer with 56 bytes
// to spare).
inline double* aligned64(double* p) {
  const auto addr = reinterpret_cast<std::uintptr_t>(p);
  return p + ((64 - addr % 64) % 64) / sizeof(double);
}

// x y z vx vy vz wx wy of each particle in one 64-byte-aligned cache line
// (wz is read from Particles).
class BodyRecords {
 public:
  static constexpr int width = 8;
  // One spare record for the alignment.
  // Every record is packed before it is read, so a store of the right size
  // is kept as it is (a short run, e.g. one FIRE step, would otherwise spend
  // a pass over all records zeroing them).
  void resize(std::size_t n) {
    const std::size_t size = static_cast<std::size_t>(width) * (n + 1);
    if (store_.size() != size) store_.assign(size, 0.0);
  }
  double* data() { return aligned64(store_.data()); }
  const double* data() const { return aligned64(const_cast<double*>(store_.data())); }
  void pack(const Particles& p, int i) {
    double* r = data() + static_cast<std::size_t>(width) * i;
    r[0] = p.x[i], r[1] = p.y[i], r[2] = p.z[i];
    r[3] = p.vx[i], r[4] = p.vy[i], r[5] = p.vz[i];
    r[6] = p.wx[i], r[7] = p.wy[i];
  }

 private:
  std::vector<double> store_;
};

struct PairBlocks {
  static constexpr int lanes = 8;
  int particles = 0;
  std::vector<int> slot_begin;  // block b's slots: [slot_begin[b], slot_begin[b + 1])
  // lanes per slot: the neighbour j, or the lane's own particle (padding);
  // 64-bit so that GCC vectorises the lane loop 8 wide, as the doubles.
  std::vector<std::int64_t> nbr;
  std::vector<double> shear;   // 3 lanes per slot: component c of lane l at lanes c + l
  std::vector<double> j_side;  // 6 lanes per slot: fx fy fz tx ty tz to subtract from j
  std::vector<int> position;   // per half-list entry e: lanes * slot + lane
  // Per particle j, in list order, where its shares start in j_side (the
  // entries in which it is the neighbour).
  std::vector<int> rev_offset, rev_share;
  // Per block: the smallest i of its particles' reverse entries (the
  // number of particles if none). Its shares are all in once the blocks
  // from that i's on have been evaluated.
  std::vector<int> rev_first;

  int blocks() const { return static_cast<int>(slot_begin.size()) - 1; }
  // Layout from the half list's pairs (not its histories).
  void build(const PairList& half, int particle_count);
  void load_history(const PairList& half);
  void store_history(PairList& half) const;
};

// Pair forces and torques on the particles of blocks [b0, b1) (one
// thread's range): each block's own half-list entries, written (not added)
// into out, their neighbours' shares into the j-side buffer; and right
// after each block, while the shares are still in cache, the shares of the
// blocks whose reverse entries all lie in [b0, b1). Returns the largest
// overlap. uniform: every particle has the radius and mass of particle 0.
double pair_blocks_forces(KernelRoute route, const Particles& p, const BodyRecords& rec,
                          PairBlocks& pb, const law::Params& lp, bool update, bool uniform,
                          int b0, int b1, const ForceArrays& out);
// The rest of [b0, b1)'s shares, from the ranges before it: once every
// range's pair_blocks_forces is done.
void remaining_j_side_forces(const PairBlocks& pb, int b0, int b1, const ForceArrays& out);

// Walls (each over its list, in wall order), gravity and the load on the
// particles [begin, end), after their pair forces: body_forces, with the
// walls in vector lanes on the AVX2 and AVX-512 routes (the same bits).
double body_blocks_forces(KernelRoute route, Particles& p, NeighbourList& nl, const ForceField& ff,
                          bool update, int begin, int end);

// fix nve/sphere of particles [begin, end), compiled with the kernel (same
// operations as integrator.hpp). The initial half packs their records and
// returns true when one of them moved more than the skin allows (squared
// displacement from the last build above trigger, or not finite).
bool initial_integrate_blocks(KernelRoute route, Particles& p, BodyRecords& records,
                              const NeighbourList& nl, double trigger, double dt, int begin,
                              int end);
void final_integrate_blocks(KernelRoute route, Particles& p, double dt, int begin, int end);

// Equal radii and masses everywhere.
bool uniform_spheres(const Particles& p);

}  // namespace cvd::dem
