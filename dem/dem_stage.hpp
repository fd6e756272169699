#pragma once
// The DEM stage as one step (docs/model.md §5, docs/static_routes.md): the
// settled state and the loaded response of one scene, by the scene's route
// (damped dynamics, linear response, or the static minimiser / auto routes),
// started from the lattice, resumed from a checkpoint of the same scene
// (dynamics only), or taken over from another run's settled state. Values
// only: the caller writes the snapshots, the ParaView files and
// summary.json (dem_output.hpp's to_json of the result's summary).
#include <functional>
#include <string>
#include <vector>

#include "dem/checkpoint.hpp"
#include "dem/config.hpp"
#include "dem/dem_output.hpp"
#include "dem/engine.hpp"
#include "dem/protocol.hpp"

namespace cvd::dem {

// Where the stage begins. Default: from the lattice standing in the engine.
struct StageStart {
  // Resuming: the engine holds a restored checkpoint taken in stage `from`;
  // for from == relax, `resumed` holds the recorded settled state and its
  // settle (docs/run_directory.md). Only the dynamics route resumes.
  bool resuming = false;
  Stage from = Stage::settle;
  ProtocolResult resumed;
  // Another run's settled state (its DIR/dem/settled.bin), and the run
  // directory it came from, as the summary names them.
  const Checkpoint* settled = nullptr;
  std::string settled_file, settled_dir;
};

struct StageResult {
  ProtocolResult states;  // initial = the settled state, final_state = the loaded rest state
  DemSummary summary;     // what summary.json records
  // How each route stage was solved, one line each, for the user (the
  // static routes' stages, a linear route's fall-back); empty for dynamics.
  std::vector<std::string> route_lines;
};

// Whether route `r` resumes a checkpoint (damped dynamics only: the static
// and linear routes start again from the lattice).
bool route_resumes(Route r);

// Runs the stage on `e` (built from `c`, possibly restored as `start` says)
// by the route c.protocol.route. `hooks` are called as run_protocol calls
// them (initial_recorded when the settled state is recorded, at_check after
// each check); `note` receives lines a user should read while it runs (the
// fall-backs). Throws SimulationFailure on a blow-up or a stage that does
// not come to rest, std::runtime_error when a linear solve refuses the
// network. The summary's wall times are split at the recorded settled
// state (settle time 0 for a state taken over from another run).
StageResult settle_and_load(Engine& e, const DemConfig& c, const StageStart& start, const ProtocolHooks& hooks,
                            const std::function<void(const std::string&)>& note);

}  // namespace cvd::dem
