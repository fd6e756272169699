#pragma once
// The load's path in time (scene key load.ramp_steps). docs/model.md §5 puts
// F_app on at once after the settle; with friction the answer depends on the
// path (the sudden load overshoots and slips contacts that a slow rise keeps
// stuck), so a scene may instead raise it linearly over ramp_steps time
// steps and hold it, as a LAMMPS deck does with `fix addforce` and a
// ramp() variable. The static routes are quasi-static by construction and
// ignore it.
#include <cstdint>
#include <vector>

namespace cvd::dem {

struct LoadRamp {
  std::int64_t start = 0;     // global step the rise begins at (the settle's end)
  std::int64_t steps = 0;     // steps of the rise; 0 = the sudden load
  double force = 0;           // F_app [mg], total
  std::vector<long> loaded;   // particles sharing it
  std::int64_t end() const { return start + steps; }
  // True while the step that starts at global step `step` is inside the rise.
  bool rising_at(std::int64_t step) const { return step < end(); }
  // True while the relax criterion waits: up to and including the ramp's
  // last step, whose state a LAMMPS deck's next `run` starts from (its fix
  // halt tests no step before that run's first).
  bool holds_criterion_at(std::int64_t step) const { return steps > 0 && step <= end(); }
};

// The fraction of F_app on during the time step that ends at global step
// `step`: k / ramp_steps for the k-th step after `start`, 1 from the ramp's
// last step on; LAMMPS' ramp() evaluated at that step.
double ramp_fraction(const LoadRamp& r, std::int64_t step);

// Puts -(force / count) * fraction on the loaded particles' fext_z (the
// others keep theirs): the deck's `addforce` of ramp(0, -force / count).
void set_load_on(std::vector<double>& fext_z, double force, double fraction, const std::vector<long>& loaded);

}  // namespace cvd::dem
