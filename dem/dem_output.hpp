#pragma once
// The DEM stage's files for people: ParaView (.vtp particles with radius,
// velocity, displacement from the initial state, force and torque; a .pvd
// series; the contact network as lines carrying the force) and
// dem/summary.json. Every file is written to a temporary name and renamed.
#include <array>
#include <string>
#include <vector>

#include "dem/config.hpp"
#include "dem/snapshot.hpp"

namespace cvd::dem {

// Particles of `s`, displacement measured from `reference` (same order).
void write_particles_vtp(const std::string& path, const Snapshot& s, const Snapshot& reference);

// Pair contacts as lines between the centres, wall contacts as lines from the
// contact point to the centre; cell data: force (vector), |force|, normal
// force magnitude, sliding flag, kind (0 pair, 1 + wall index for walls).
void write_contacts_vtp(const std::string& path, const Snapshot& s);

// A ParaView collection of (time, file) entries.
void write_pvd(const std::string& path, const std::vector<std::pair<double, std::string>>& files);

struct StageNumbers {
  std::int64_t steps = 0, end_step = 0;
  double ke_per_particle = 0, max_force = 0;
};

struct DemSummary {
  std::string scene_hash;  // the scene's content hash (docs/run_directory.md), 16 hex digits
  long particles = 0;
  int threads = 0;  // the most threads a step used
  // Whether the count was chosen by measured speed, and the steps run on
  // one thread and on `threads` threads (this process; a resumed run counts
  // from its checkpoint).
  bool threads_by_speed = false;
  std::int64_t steps_on_one_thread = 0, steps_on_all_threads = 0;
  double dt = 0;
  StageNumbers settle, relax;
  double wall_seconds = 0;
  // The wall time split at the recorded settled state: the settle, and the
  // perturbation and response (settle_seconds = 0 for a run started from
  // another run's settled state, `settled_from`, that run's directory).
  double settle_seconds = 0, response_seconds = 0;
  std::string settled_from;
  double final_ke_per_particle = 0;
  double max_residual_force = 0;  // largest |net force| on a particle, final state
  std::array<Vec3, wall_count> wall_force_initial{}, wall_force_final{};
  std::vector<long> loaded;
  double load = 0;
  std::int64_t ramp_steps = 0;  // load.ramp_steps: the steps the load rose over (0 = at once)
  long pair_contacts_final = 0, wall_contacts_final = 0;
  bool resumed = false;
  // How the response was obtained: "dynamics" (perturb and relax) or
  // "linear" (one solve of the settled contact network, dem/static/).
  std::string route = "dynamics";
  double linear_residual = 0, linear_seconds = 0;
  long linear_unknowns = 0;
  int linear_rounds = 0;             // solves of the active-set iteration
  bool linear_set_converged = true;  // the last solve changed no contact
  long linear_opened = 0, linear_slid = 0;
  long linear_closed = 0, linear_near = 0;  // near contacts that closed, and watched
  long linear_frozen = 0;  // contacts held at their increment's start status after cycling
  int linear_increments = 0, linear_factorisations = 0;
  // The static routes (minimiser, auto; dem/static/): why this route, and
  // how each stage (settle, response) was solved.
  struct RouteStage {
    std::string stage, method, reason;
    bool fell_back = false;        // the static solve failed and dynamics took over
    int iterations = 0, factorisations = 0;  // of the static solver alone
    std::int64_t fall_steps = 0;   // damped-dynamics steps before the static solve (the frictional fall)
    double max_force = 0;          // static residual by the DEM's force call [mg]
    int rounds = 0;                // static solves, each followed by a hold (more than one: a hold left the balance)
    std::int64_t hold_steps = 0;   // damped-dynamics steps after them, the last of which confirmed the rest state
    double hold_drift = 0;         // largest displacement during them [d]
    double seconds = 0;
  };
  std::string route_reason;
  std::vector<RouteStage> route_stages;
};

// Total force each wall receives from the particles (minus the sum of the
// wall-contact forces on the particles).
std::array<Vec3, wall_count> wall_forces(const Snapshot& s);

// summary.json's text (docs/output.md), and the file written with it.
std::string to_json(const DemSummary& s);
void write_summary_json(const std::string& path, const DemSummary& s);

}  // namespace cvd::dem
