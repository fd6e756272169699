#pragma once
// The DEM engine: particles, walls, neighbour list and force field, advanced
// one velocity-Verlet step at a time in LAMMPS' order (initial integrate,
// neighbour check, forces, final integrate).
#include <cstdint>

#include "dem/config.hpp"
#include "dem/forces.hpp"
#include "dem/neighbour_list.hpp"
#include "dem/particles.hpp"
#include "dem/snapshot.hpp"

namespace cvd::dem {

struct Energies {
  double translational = 0, rotational = 0;  // [mgd], totals
  double total() const { return translational + rotational; }
};

// Threads worth using for n particles: below about 2000 particles per
// thread the two barriers per step cost more than the work they split
// (measured on 2 shared cores), so small runs use fewer threads. requested
// <= 0 means all cores.
int effective_threads(int requested, std::size_t particles);

class Engine {
 public:
  // threads <= 0: all cores (omp_get_max_threads).
  Engine(const DemConfig& c, Particles initial, int threads);

  // LAMMPS `run` setup: forces of the current state without advancing the
  // histories. Call before stepping and whenever an external force changes.
  void setup();
  void step() { run(1); }
  // `steps` velocity-Verlet steps, all in one parallel region with two
  // barriers per step (positions, then forces); each thread owns a fixed
  // block of particles and their force arrays (pairs reaching past it go
  // through a small overflow summed in thread order), so the result is the
  // same bit for bit from run to run for a given thread count.
  void run(std::int64_t steps);

  Energies kinetic_energy() const;
  double max_force() const;        // largest |f_i| of the last force call [mg]
  // Largest overlap seen during the last run() call [d].
  double max_overlap() const { return stats_.max_overlap; }

  // Full state with every pair and wall contact (forces re-evaluated from the
  // current state without touching the histories, as LAMMPS' pair single()).
  Snapshot snapshot() const;

  Particles& particles() { return p_; }
  const Particles& particles() const { return p_; }
  NeighbourList& neighbours() { return nl_; }
  const NeighbourList& neighbours() const { return nl_; }
  const ForceField& force_field() const { return ff_; }
  std::int64_t step_count() const { return step_; }
  void set_step_count(std::int64_t s) { step_ = s; }
  double dt() const { return dt_; }
  int threads() const { return threads_; }

 private:
  DemConfig config_;
  double dt_;
  int threads_;
  Particles p_;
  ForceField ff_;
  NeighbourList nl_;
  ForceScratch scratch_;
  ForceStats stats_;
  std::int64_t step_ = 0;
  void run_threaded(std::int64_t steps);
};

}  // namespace cvd::dem
