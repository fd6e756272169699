#pragma once
// The DEM engine: particles, walls, neighbour list and force field, advanced
// one velocity-Verlet step at a time in LAMMPS' order (initial integrate,
// neighbour check, forces, final integrate).
#include <cstdint>

#include "dem/config.hpp"
#include "dem/forces.hpp"
#include "dem/neighbour_list.hpp"
#include "dem/pair_kernel.hpp"
#include "dem/particles.hpp"
#include "dem/snapshot.hpp"
#include "dem/thread_picker.hpp"

namespace cvd::dem {

struct Energies {
  double translational = 0, rotational = 0;  // [mgd], totals
  double total() const { return translational + rotational; }
};

// The thread count to try first for n particles (ThreadPicker then
// measures): one below about 2000 particles per thread, where two barriers
// per step weigh most. requested <= 0 means all cores.
int effective_threads(int requested, std::size_t particles);

class Engine {
 public:
  // threads > 0: that many; threads <= 0: 1 or all cores
  // (omp_get_max_threads), whichever runs faster (ThreadPicker).
  Engine(const DemConfig& c, Particles initial, int threads);

  // LAMMPS `run` setup: forces of the current state without advancing the
  // histories. Call before stepping and whenever an external force changes.
  void setup();
  void step() { run(1); }
  // `steps` velocity-Verlet steps, all in one parallel region with two
  // barriers per step (positions, then forces); each thread owns a fixed
  // range of particles (pair_kernel.hpp: the force on a particle is its own
  // pairs' sum plus its neighbours' shares in list order, whatever the
  // thread count), so the result is the same bit for bit from run to run
  // and across thread counts.
  void run(std::int64_t steps);
  // Which compiled pair kernel run() uses (default: the best this CPU has);
  // throws std::invalid_argument for a route not built or not supported.
  void set_kernel_route(KernelRoute r) { route_ = resolve_kernel_route(r); }
  KernelRoute kernel_route() const { return route_; }

  Energies kinetic_energy() const;
  double max_force() const;        // largest |f_i| of the last force call [mg]
  // Largest overlap seen during the last run() call [d].
  double max_overlap() const { return stats_.max_overlap; }

  // Full state with every pair and wall contact (forces re-evaluated from the
  // current state without touching the histories, as LAMMPS' pair single()).
  Snapshot snapshot() const;

  Particles& particles() { return p_; }
  const Particles& particles() const { return p_; }
  // The canonical half list with the histories up to date. The non-const
  // access may change lists or histories, so the next run() lays the
  // kernel's blocks out again from it.
  NeighbourList& neighbours() {
    sync_out();
    layout_valid_ = history_loaded_ = false;
    return nl_;
  }
  const NeighbourList& neighbours() const {
    sync_out();
    return nl_;
  }
  const ForceField& force_field() const { return ff_; }
  std::int64_t step_count() const { return step_; }
  void set_step_count(std::int64_t s) { step_ = s; }
  double dt() const { return dt_; }
  // The most threads a step uses, and the request as given to the
  // constructor (<= 0: chosen by speed).
  int threads() const { return threads_; }
  int requested_threads() const { return requested_threads_; }
  // Changes the request (as in the constructor) between runs: the result
  // is the same bit for bit whatever the thread count.
  void set_threads(int threads);
  // Steps run so far on one thread and on threads() threads.
  std::int64_t steps_on(int threads) const { return picker_.steps_on(threads); }

 private:
  DemConfig config_;
  double dt_;
  int requested_threads_;
  int threads_;
  ThreadPicker picker_;
  Particles p_;
  ForceField ff_;
  // Mutable: a const reader of the lists gets the kernel's newer
  // histories copied into them first (sync_out).
  mutable NeighbourList nl_;
  ForceScratch scratch_;
  ForceStats stats_;
  std::int64_t step_ = 0;
  KernelRoute route_ = resolve_kernel_route(KernelRoute::automatic);
  // The pair kernel's layout of the half list and how it stands to nl_:
  // laid out from its pairs, holding its histories, holding newer ones.
  PairBlocks blocks_;
  BodyRecords records_;
  bool layout_valid_ = false, history_loaded_ = false;
  // Each thread's range of kernel blocks (balance_blocks), kept between runs
  // while the blocks and the team stay the same.
  std::vector<int> block_ranges_;
  bool ranges_valid_ = false;
  mutable bool blocks_ahead_ = false;
  void sync_out() const {
    if (blocks_ahead_) blocks_.store_history(nl_.pairs());
    blocks_ahead_ = false;
  }
  void run_threaded(std::int64_t steps, int nt);
};

}  // namespace cvd::dem
