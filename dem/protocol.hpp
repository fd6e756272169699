#pragma once
// The settle / perturb / relax protocol (docs/model.md §5): integrate from rest
// until the kinetic energy per particle and the largest net force are below
// their tolerances (checked every check_every steps of the global step
// count, as the LAMMPS deck's fix halt does), record the state, add the load
// to the top particle(s) nearest the axis, relax the same way, record again.
// A run that blows up stops with SimulationFailure saying why.
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>

#include "dem/config.hpp"
#include "dem/engine.hpp"
#include "dem/failure.hpp"
#include "dem/load_ramp.hpp"
#include "dem/snapshot.hpp"

namespace cvd::dem {


enum class Stage { settle = 0, relax = 1, done = 2 };
const char* stage_name(Stage s);

struct Progress {
  Stage stage;
  std::int64_t step;          // global step
  std::int64_t stage_steps;   // steps in this stage so far
  double ke_per_particle;     // [mgd]
  double max_force;           // [mg]
  double ke_tol;
};

struct StageSummary {
  std::int64_t steps = 0;        // steps taken in the stage
  std::int64_t end_step = 0;     // global step at its end
  double ke_per_particle = 0, max_force = 0;
};

// Largest overlap tolerated before the run is declared unstable [d].
inline constexpr double blowup_overlap = 0.05;

// Checks for a blow-up; throws SimulationFailure. `energy_bound` is the
// largest kinetic energy the protocol can release (all potential energy of
// gravity and load), total [mgd].
void check_stability(const Engine& e, double max_overlap_seen, double ke_total,
                     double energy_bound);

// The energy a settling packing can release at most: m g z summed over the
// particles plus the load times the packing height, plus one mgd.
double kinetic_energy_bound(const DemConfig& c, const Particles& p);

// Hooks for the caller: progress at every check, and a chance to checkpoint.
struct ProtocolHooks {
  std::function<void(const Progress&)> progress;
  // Called after each check with the engine and the current stage; the
  // caller may write a checkpoint.
  std::function<void(const Engine&, Stage, const StageSummary& settle)> at_check;
  // Called when the settled state is recorded (before the load).
  std::function<void(const Snapshot&, const StageSummary&)> initial_recorded;
};

struct ProtocolResult {
  Snapshot initial, final_state;
  StageSummary settle, relax;
};

// Runs the protocol on `e`. A fresh run starts with the setup force call at
// the beginning of the settle. Resuming from a checkpoint (resuming = true)
// continues stage `from` where the restored engine stands, without a setup
// call, so that the steps are the same as the uninterrupted run's; for
// from == relax the caller restores `resumed.initial` and `resumed.settle`.
ProtocolResult run_protocol(Engine& e, const DemConfig& c, const std::vector<long>& loaded,
                            const ProtocolHooks& hooks, Stage from = Stage::settle,
                            ProtocolResult resumed = {}, bool resuming = false);

// The relax applies the load as the scene says: at once (docs/model.md §5), or
// rising over load.ramp_steps steps (dem/load_ramp.hpp).
//
// The perturb-and-relax half of the protocol from a settled state already
// standing in the engine at rest, with no load (e.g. restored from another
// run's DIR/dem/settled.bin): `settled.initial` and `settled.settle` are
// that state and its settle; adds the load, relaxes, records the final state.
ProtocolResult perturb_and_relax(Engine& e, const DemConfig& c, const std::vector<long>& loaded,
                                 const ProtocolHooks& hooks, ProtocolResult settled);

// One stage of damped dynamics: integrate until the kinetic energy per
// particle is below ke_tol and the largest net force below force_tol, checked
// at multiples of check_every of the global step count; `start` is the global
// step the stage began at. Throws SimulationFailure after max_steps or on a
// blow-up. (The static routes use it to hold their end states at rest.)
// With a `ramp`, the loaded particles' fext_z follows it step by step while
// it rises, and the stage cannot end before it has risen (the ramp's steps
// count towards max_steps).
StageSummary damp_to_rest(Engine& e, const DemConfig& c, Stage stage, double ke_tol,
                          double energy_bound, const ProtocolHooks& hooks,
                          const StageSummary& settle, std::int64_t start,
                          const LoadRamp* ramp = nullptr);

// damp_to_rest for at most `limit` steps from `start`: at_rest says whether
// the rest test passed; a blow-up still throws. (The static routes bound
// their holds with it, docs/static_routes.md.)
struct RestOutcome {
  StageSummary summary;
  bool at_rest;
};
RestOutcome damp_until_rest(Engine& e, const DemConfig& c, Stage stage, double ke_tol, double energy_bound,
                            const ProtocolHooks& hooks, const StageSummary& settle, std::int64_t start,
                            std::int64_t limit, const LoadRamp* ramp = nullptr);

// Puts the load F_app / count on the loaded particles (fext_z).
void apply_load(Particles& p, const DemConfig& c, const std::vector<long>& loaded);

// The scene's load path (load.ramp_steps) for a relax starting at global
// step `settle_end`.
LoadRamp load_ramp(const DemConfig& c, const std::vector<long>& loaded, std::int64_t settle_end);

}  // namespace cvd::dem
