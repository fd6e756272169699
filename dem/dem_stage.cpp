// settle_and_load() reads as the stage: pick the start, run the route, summarise.
// Each piece below says what it adds.
#include "dem/dem_stage.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <utility>

#include "dem/packing.hpp"
#include "dem/static/linear_route.hpp"
#include "dem/static/static_route.hpp"

namespace cvd::dem {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

bool is_static(Route r) { return r == Route::minimiser || r == Route::automatic; }

// What a route returned: the states, and the route's own account (the
// linear solves' statistics, the static routes' stages) when it has one.
struct Routed {
  ProtocolResult states;
  std::optional<LinearRouteResult> linear;
  std::optional<StaticRouteResult> statics;
};

// From the lattice standing in the engine, or (dynamics) from the restored
// checkpoint `start` describes.
Routed from_lattice(Engine& e, const DemConfig& c, const std::vector<long>& loaded, const StageStart& start,
                    const ProtocolHooks& hooks, const std::function<void(const std::string&)>& note) {
  Routed out;
  if (c.protocol.route == Route::linear) {
    out.linear = run_linear_route(e, c, loaded, hooks, note);
    out.states = out.linear->states;
  } else if (is_static(c.protocol.route)) {
    out.statics = run_static_route(e, c, loaded, hooks, note);
    out.states = out.statics->states;
  } else {
    out.states = run_protocol(e, c, loaded, hooks, start.from, start.resumed, start.resuming);
  }
  return out;
}

// From another run's settled state: restored into the engine and recorded
// as this run's settled state (hooks.initial_recorded), then the route's
// response half alone.
Routed from_settled(Engine& e, const DemConfig& c, const std::vector<long>& loaded, const StageStart& start,
                    const ProtocolHooks& hooks, const std::function<void(const std::string&)>& note) {
  restore_checkpoint(e, *start.settled);
  e.setup();
  ProtocolResult settled;
  settled.settle = start.settled->settle;
  settled.initial = e.snapshot();
  if (hooks.initial_recorded) hooks.initial_recorded(settled.initial, settled.settle);
  Routed out;
  if (c.protocol.route == Route::linear) {
    out.linear = linear_response_of_settled(e, c, loaded, hooks, note, std::move(settled));
    out.states = out.linear->states;
  } else if (is_static(c.protocol.route)) {
    StaticRouteResult taken;
    taken.states = std::move(settled);
    DemSummary::RouteStage settle_info;
    settle_info.stage = "settle";
    settle_info.method = "taken from " + start.settled_file;
    taken.stages.push_back(settle_info);
    out.statics = static_response_of_settled(e, c, loaded, hooks, note, std::move(taken));
    out.states = out.statics->states;
  } else {
    out.states = perturb_and_relax(e, c, loaded, hooks, std::move(settled));
  }
  return out;
}

StageNumbers numbers(const StageSummary& s) { return {s.steps, s.end_step, s.ke_per_particle, s.max_force}; }

// The summary every route shares: counts, threads, the two stages, the
// final state's residual and wall forces, the load.
DemSummary common_summary(const Engine& e, const DemConfig& c, const ProtocolResult& r,
                          const std::vector<long>& loaded) {
  DemSummary s;
  s.particles = static_cast<long>(r.final_state.size());
  s.threads = e.threads();
  s.threads_by_speed = e.requested_threads() <= 0 && e.threads() > 1;
  s.steps_on_one_thread = e.steps_on(1);
  s.steps_on_all_threads = e.threads() > 1 ? e.steps_on(e.threads()) : 0;
  s.dt = c.protocol.dt;
  s.settle = numbers(r.settle);
  s.relax = numbers(r.relax);
  s.final_ke_per_particle = r.relax.ke_per_particle;
  for (const auto& f : r.final_state.force)
    s.max_residual_force = std::max(s.max_residual_force, std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]));
  s.wall_force_initial = wall_forces(r.initial);
  s.wall_force_final = wall_forces(r.final_state);
  s.loaded = loaded;
  s.load = c.load.force;
  s.ramp_steps = c.load.ramp_steps;
  s.pair_contacts_final = static_cast<long>(r.final_state.contacts.size());
  s.wall_contacts_final = static_cast<long>(r.final_state.wall_contacts.size());
  return s;
}

// The linear route's solves; a fall-back to dynamics becomes a route stage
// and a line for the user.
void add_linear_route(DemSummary& s, const LinearRouteResult& linear, std::vector<std::string>& lines) {
  s.route = "linear";
  const LinearResponse& l = linear.response;
  s.linear_residual = l.residual;
  s.linear_seconds = linear.solve_seconds;
  s.linear_unknowns = l.dofs;
  s.linear_rounds = l.active_set_rounds;
  s.linear_set_converged = l.active_set_converged;
  s.linear_opened = l.opened;
  s.linear_slid = l.slid;
  s.linear_closed = l.closed;
  s.linear_frozen = l.frozen;
  s.linear_near = l.candidates;
  s.linear_increments = l.increments;
  s.linear_factorisations = l.factorisations;
  if (linear.fallback_reason.empty()) return;
  s.linear_set_converged = false;
  s.route_reason = "linear response failed (" + linear.fallback_reason + "); fell back to damped dynamics";
  DemSummary::RouteStage st;
  st.stage = "response";
  st.method = "dynamics";
  st.reason = linear.fallback_reason;
  st.fell_back = true;
  st.seconds = s.response_seconds;
  s.route_stages.push_back(st);
  lines.push_back("response by dynamics: " + s.route_reason);
}

// The static routes' reason and stages, one line each for the user.
void add_static_route(DemSummary& s, Route route, const StaticRouteResult& statics,
                      std::vector<std::string>& lines) {
  s.route = route == Route::minimiser ? "minimiser" : "auto";
  s.route_reason = statics.reason;
  s.route_stages = statics.stages;
  for (const auto& st : statics.stages)
    lines.push_back(fmt::format("{} by {}{}{} ({:.3g} s)", st.stage, st.method, st.reason.empty() ? "" : ": ",
                                st.reason, st.seconds));
}

}  // namespace

bool route_resumes(Route r) { return r == Route::dynamics; }

StageResult settle_and_load(Engine& e, const DemConfig& c, const StageStart& start, const ProtocolHooks& hooks,
                            const std::function<void(const std::string&)>& note) {
  const auto loaded = loaded_particles(c.box, c.load.particles);
  // The wall time is split where the settled state is recorded.
  const auto t0 = Clock::now();
  auto t_settled = t0;
  ProtocolHooks timed = hooks;
  timed.initial_recorded = [&](const Snapshot& s, const StageSummary& settle) {
    t_settled = Clock::now();
    if (hooks.initial_recorded) hooks.initial_recorded(s, settle);
  };

  Routed routed;
  if (start.settled) {
    routed = from_settled(e, c, loaded, start, timed, note);
  } else {
    routed = from_lattice(e, c, loaded, start, timed, note);
  }
  const double seconds = seconds_between(t0, Clock::now());
  // A settled state taken over took no time here.
  const double settle_seconds = start.settled ? 0.0 : seconds_between(t0, t_settled);

  StageResult out;
  out.states = std::move(routed.states);
  DemSummary& s = out.summary;
  s = common_summary(e, c, out.states, loaded);
  s.wall_seconds = seconds;
  s.settle_seconds = settle_seconds;
  s.response_seconds = seconds - settle_seconds;
  s.settled_from = start.settled ? start.settled_dir : "";
  s.resumed = start.resuming;
  if (routed.linear) add_linear_route(s, *routed.linear, out.route_lines);
  if (routed.statics) add_static_route(s, c.protocol.route, *routed.statics, out.route_lines);
  return out;
}

}  // namespace cvd::dem
