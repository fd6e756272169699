#include "dem/static/static_route.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "dem/static/contact_stiffness.hpp"
#include "dem/derived.hpp"
#include "dem/static/fire.hpp"
#include "dem/static/minimiser.hpp"

namespace cvd::dem {
namespace {

using Clock = std::chrono::steady_clock;

// FIRE's time step over the dynamics' (t_c/50): stable with the contact
// damping up to about 5-6 on the reference boxes (7 already restarts every
// step), so 5.
constexpr double fire_dt_factor = 5.0;

// With friction the settled state depends on the path. Damped dynamics from
// rest overshoots the static compression and its rebound reverses the
// friction at the side walls: in the 7 x 7 x 14 box at mu = 1 the side walls
// end up pulling the packing down by 91 mg (the base carries 1463 mg of the
// 1372 mg weight). FIRE from the lattice relaxes monotonically: the walls'
// friction stays mobilised upwards (+27 mg) and a later load goes wholly to
// the base (1.02 F_app against the dynamics' 0.32; base-map misfit 1.6 at
// 1 mg). The frictional settle therefore runs damped dynamics for the fall
// and its rebound, where the contacts' slips are decided, and lets FIRE
// finish the long ring-down: with ring_down = 100 t_c (5000 steps at t_c/50)
// the 1 mg base-map misfit against dynamics is 1e-3 (40 t_c: 7.6e-2,
// 200 t_c: 3e-3; relaxing at 1.5 g first instead: 0.46). Measured on that
// box (static-s2 notes); a scene's height, not its width, sets the fall.
constexpr double ring_down_collision_times = 100;

// A static solve finds a balance of forces, and an unstable balance passes
// that test too: on a lattice with vacancies FIRE keeps the lattice's
// symmetry and can stop with a sphere perched over a hole, its net force
// below the tolerance, where the slightest push makes it fall (measured on
// the 40 d frictionless box with 2 % vacancies: the hold after FIRE still
// had a largest force of 0.1 mg and 3e-7 mgd per particle after 50000
// steps). The hold after the solve is the stability test: damped dynamics
// leaves an unstable balance. A hold that is not at rest after
// hold_limit_steps hands its state, the symmetry now broken, back to the
// solver, up to static_rounds times; then the next solver, then damped
// dynamics from the stage's start.
constexpr int static_rounds = 4;
// Ten rest checks, and at least 200 t_c: a stable balance passes at the
// first check (1000 steps) on every reference box.
std::int64_t hold_limit_steps(const DemConfig& c, double dt) {
  const auto t_c = static_cast<std::int64_t>(std::ceil(200 * derive(c).t_c_pair / dt));
  return std::max<std::int64_t>(10 * std::max(1, c.protocol.check_every), t_c);
}

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct EngineState {
  Particles particles;
  NeighbourList::State nl;
  std::int64_t step;
};
EngineState save(const Engine& e) { return {e.particles(), e.neighbours().state(), e.step_count()}; }
void restore(Engine& e, const EngineState& s) {
  e.particles() = s.particles;
  e.neighbours().restore(s.nl);
  e.set_step_count(s.step);
}

double largest_displacement(const Particles& a, const Particles& b) {
  double m = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    m = std::max(m, std::sqrt(std::pow(a.x[i] - b.x[i], 2) + std::pow(a.y[i] - b.y[i], 2) +
                              std::pow(a.z[i] - b.z[i], 2)));
  return m;
}

// How a static solve ended: converged, or why not.
struct Attempt {
  bool converged;
  std::string reason;
  int iterations, factorisations;  // of the static solver
  std::int64_t fall_steps;         // damped dynamics before it
  double max_force;
  std::string method;
};

// The static solves' force tolerance: a tenth of the scene's, and tighter
// for loads below 0.1 mg, so that their residuals stay 1e-6 of the load (a
// static solve reaches 1e-8 mg in a few more iterations; damped dynamics
// cannot). A tenth, because the hold's rest test is the scene's tolerance
// itself: a solve that stops just under it leaves forces that the hold's
// own oscillation carries above it, slowly damped in a large frictionless
// box (the 80 d box at mu = 0: three rounds and 21000 hold steps with FIRE
// at the tolerance; one round, 3100 FIRE and 1000 hold steps at a tenth).
// Not 1e-7 of the load: at 0.01 mg (1e-9 mg) FIRE on the 40 d frictionless
// box was still at 1.6e-9 mg after its 1e5 steps, and the settle fell back
// to damped dynamics.
double static_force_tol(const DemConfig& c) {
  const double f = std::fabs(c.load.force);
  const double tol = 0.1 * c.protocol.force_tol;
  return f > 0 ? std::min(tol, 1e-6 * f) : tol;
}

Attempt newton_attempt(Engine& e, const DemConfig& c, bool response) {
  MinimiserOptions o;
  o.force_tol = static_force_tol(c);
  o.gravity_start = response ? 1.0 : 0.0;
  const MinimiserResult m = minimise(e, o);
  return {m.converged, m.reason, m.iterations, m.factorisations, 0, m.max_force, "minimiser (Newton, active set)"};
}

Attempt fire_attempt(Engine& e, const DemConfig& c, bool settle) {
  FireOptions o;
  o.force_tol = static_force_tol(c);
  // 200-800 steps on the lattices of the reference boxes (7 to 70 lattice
  // constants); with vacancies, whose neighbours fall into the holes, 2e4
  // to 5e4 (the 40 d box with 2 % vacancies: 20350; 25 of 26 boxes of 4
  // and 6 lattice constants with 5-10 %: 2.1e4-5e4, the last not in 4e5).
  // The damped dynamics that takes over needs 2e5-6.6e5 steps on those
  // boxes, so a FIRE that fails costs at most half as much again.
  o.max_steps = std::min<std::int64_t>(c.protocol.max_steps, 100000);
  std::int64_t fall = 0;
  std::string method = "minimiser (FIRE)";
  bool friction = c.contact.mu > 0;
  for (const auto& w : c.wall) friction = friction || w.mu > 0;
  if (settle && friction) {
    const auto steps_ring = static_cast<std::int64_t>(std::ceil(ring_down_collision_times * derive(c).t_c_pair / e.dt()));
    e.setup();
    e.run(steps_ring);
    fall = steps_ring;
    method = fmt::format("minimiser (damped dynamics for the fall, {} steps, then FIRE)", steps_ring);
  }
  const FireResult f = fire_relax_scaled(e, c, fire_dt_factor, o);
  return {f.converged, f.reason, static_cast<int>(f.steps), 0, fall, f.max_force, method};
}

// One stage (settle or response) by the static solvers in turn (Newton with
// the active set for the response, FIRE), each from the stage's start, then
// held by damped dynamics; when none converges, damped dynamics from the
// stage's start.
// Long: the solvers, their rounds and the fall-back share the stage's
// record, its start state and the failures so far; split, each part would
// take all of them.
StageSummary static_stage(Engine& e, const DemConfig& c, Stage stage, double energy_bound,
                          const ProtocolHooks& hooks, const StageSummary& settle,
                          DemSummary::RouteStage& info,
                          const std::function<void(const std::string&)>& note) {
  const auto t0 = Clock::now();
  const double ke_tol = stage == Stage::settle ? c.protocol.settle_ke_tol : c.protocol.relax_ke_tol;
  const std::int64_t start = e.step_count();
  const EngineState before = save(e);
  info.stage = stage == Stage::settle ? "settle" : "response";
  // From the lattice the frictional Newton iteration loses its active set
  // (contacts opening and sliding by hundreds in the first step leave
  // mechanisms): the settle goes to FIRE directly; see static-s2 notes.
  // The response: route minimiser solves it by Newton with the active set
  // first (exact static answer), auto by FIRE first (cost in proportion to
  // the particles; Newton's factorisations grow faster, measured).
  // Spread sizes: the spheres fall from the expanded lattice into its gaps
  // (docs/model.md §2), and which gaps they fill depends on the path: a
  // disordered packing has many static states, and FIRE's (or Newton's)
  // is not the reference's. The settle is then the reference's damped
  // dynamics; the response from it is static as for equal spheres.
  if (stage == Stage::settle && c.particle.size.spread > 0) {
    info.method = "dynamics";
    info.reason = spread_sizes_settle_reason;
    e.setup();
    const StageSummary s = damp_to_rest(e, c, stage, ke_tol, energy_bound, hooks, settle, start);
    info.seconds = seconds_since(t0);
    return s;
  }
  std::vector<std::string> methods{"fire"};
  if (stage == Stage::relax)
    methods = c.protocol.route == Route::minimiser ? std::vector<std::string>{"newton", "fire"}
                                                   : std::vector<std::string>{"fire", "newton"};
  std::string failures;
  const std::int64_t hold_limit = hold_limit_steps(c, e.dt());
  // The record starts blank for each solver tried and for the fall-back
  // (what failed before is in the reason).
  const auto blank_record = [&info] {
    DemSummary::RouteStage blank;
    blank.stage = info.stage;
    info = blank;
  };
  for (const auto& method : methods) {
    blank_record();
    for (int round = 1; round <= static_rounds; ++round) {
      const Attempt a = method == "newton" ? newton_attempt(e, c, stage == Stage::relax)
                                           : fire_attempt(e, c, stage == Stage::settle && round == 1);
      if (!a.converged) {
        failures += (failures.empty() ? "" : "; ") + method + " did not converge: " + a.reason;
        break;
      }
      if (round == 1) {  // the fall, if any, runs before the first solve only
        info.method = a.method;
        info.fall_steps = a.fall_steps;
      }
      info.iterations += a.iterations;
      info.factorisations += a.factorisations;
      info.max_force = a.max_force;
      info.rounds = round;
      const Particles solved = e.particles();
      // The stage's steps count from its start (the fall's included); the
      // hold is what follows the static solve.
      const std::int64_t hold_from = e.step_count();
      e.setup();
      const RestOutcome held = damp_until_rest(e, c, stage, ke_tol, energy_bound, hooks, settle, start,
                                               hold_from - start + hold_limit);
      info.hold_steps += e.step_count() - hold_from;
      info.hold_drift = largest_displacement(solved, e.particles());
      if (held.at_rest) {
        info.reason = failures.empty() ? "" : "after " + failures;
        if (stage == Stage::settle && c.box.vacancy_fraction > 0)
          info.reason = std::string(vacancies_settle_reason) + (info.reason.empty() ? "" : "; " + info.reason);
        info.seconds = seconds_since(t0);
        return held.summary;
      }
      if (round == static_rounds)
        failures += (failures.empty() ? "" : "; ") +
                    fmt::format("{}: damped dynamics left each of its {} balances (unstable; the last hold ended "
                                "{} steps on with kinetic energy {:.3g} mgd per particle and a largest force of "
                                "{:.3g} mg)",
                                method, static_rounds, e.step_count() - hold_from, held.summary.ke_per_particle,
                                held.summary.max_force);
      // Otherwise the solver starts again from where the hold left it.
    }
    restore(e, before);
  }
  blank_record();
  info.method = "dynamics";
  info.fell_back = true;
  info.reason = failures;
  note(fmt::format("dem: the static {} did not converge ({}); falling back to damped dynamics",
                   info.stage, failures));
  e.setup();
  const StageSummary s = damp_to_rest(e, c, stage, ke_tol, energy_bound, hooks, settle, start);
  info.seconds = seconds_since(t0);
  return s;
}

}  // namespace

StaticRouteResult run_static_route(Engine& e, const DemConfig& c, const std::vector<long>& loaded,
                                   const ProtocolHooks& hooks,
                                   const std::function<void(const std::string&)>& note) {
  StaticRouteResult out;
  ProtocolResult& r = out.states;
  apply_load(e.particles(), c, {});

  DemSummary::RouteStage settle_info;
  r.settle = static_stage(e, c, Stage::settle, kinetic_energy_bound(c, e.particles()), hooks, {},
                          settle_info, note);
  out.stages.push_back(settle_info);
  e.setup();
  r.initial = e.snapshot();
  if (hooks.initial_recorded) hooks.initial_recorded(r.initial, r.settle);
  return static_response_of_settled(e, c, loaded, hooks, note, std::move(out));
}

StaticRouteResult static_response_of_settled(Engine& e, const DemConfig& c, const std::vector<long>& loaded,
                                             const ProtocolHooks& hooks,
                                             const std::function<void(const std::string&)>& note,
                                             StaticRouteResult settled) {
  StaticRouteResult out = std::move(settled);
  ProtocolResult& r = out.states;
  const double bound = kinetic_energy_bound(c, e.particles());
  DemSummary::RouteStage response_info;
  response_info.stage = "response";
  out.reason = c.protocol.route == Route::minimiser
                   ? "dem.route = minimiser: FIRE settle, Newton (active set) response"
                   : "auto: FIRE settle and response (the cheapest static solve measured: cost in "
                     "proportion to the particles), Newton then dynamics as fall-backs";
  apply_load(e.particles(), c, loaded);
  r.relax = static_stage(e, c, Stage::relax, bound, hooks, r.settle, response_info, note);
  if (response_info.reason.empty()) response_info.reason = out.reason;
  out.stages.push_back(response_info);
  e.setup();
  r.final_state = e.snapshot();
  return out;
}

}  // namespace cvd::dem
