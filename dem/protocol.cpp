#include "dem/protocol.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "dem/derived.hpp"

namespace cvd::dem {

const char* stage_name(Stage s) {
  switch (s) {
    case Stage::settle: return "settle";
    case Stage::relax: return "relax";
    default: return "done";
  }
}

double kinetic_energy_bound(const DemConfig& c, const Particles& p) {
  double e = 1.0;
  double ztop = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    e += p.mass[i] * c.protocol.gravity * p.z[i];
    ztop = std::max(ztop, p.z[i]);
  }
  return e + std::fabs(c.load.force) * (ztop + c.particle.diameter);
}

void check_stability(const Engine& e, double max_overlap_seen, double ke_total,
                     double energy_bound) {
  const double d = 2 * e.particles().radius.front();
  if (!std::isfinite(ke_total))
    throw SimulationFailure(fmt::format(
        "step {}: the kinetic energy is not finite; the time step {:.6g} is unstable",
        e.step_count(), e.dt()));
  if (max_overlap_seen > blowup_overlap * d)
    throw SimulationFailure(fmt::format(
        "step {}: a contact overlaps by {:.3g} d, more than {:.0f}% of d: the contacts are too "
        "soft for the load or the time step {:.6g} is too large",
        e.step_count(), max_overlap_seen / d, 100 * blowup_overlap, e.dt()));
  if (ke_total > energy_bound)
    throw SimulationFailure(fmt::format(
        "step {}: the kinetic energy {:.6g} mgd exceeds all the energy gravity and the load can "
        "release ({:.6g} mgd): the integration is unstable",
        e.step_count(), ke_total, energy_bound));
}

void apply_load(Particles& p, const DemConfig& c, const std::vector<long>& loaded) {
  std::fill(p.fext_z.begin(), p.fext_z.end(), 0.0);
  set_load_on(p.fext_z, c.load.force, 1.0, loaded);
}

LoadRamp load_ramp(const DemConfig& c, const std::vector<long>& loaded, std::int64_t settle_end) {
  return {settle_end, c.load.ramp_steps, c.load.force, loaded};
}

// `start` is the global step the stage began at (the settle starts at 0,
// the relax where the settle ended), so a resumed stage counts the same.
RestOutcome damp_until_rest(Engine& e, const DemConfig& c, Stage stage, double ke_tol, double energy_bound,
                            const ProtocolHooks& hooks, const StageSummary& settle, std::int64_t start,
                            std::int64_t limit, const LoadRamp* ramp) {
  const auto& pr = c.protocol;
  const double n = static_cast<double>(e.particles().size());
  const std::int64_t every = std::max(1, pr.check_every);
  StageSummary s;
  for (;;) {
    // Up to the next check (a multiple of check_every in the global count).
    const std::int64_t to_check = every - e.step_count() % every;
    const std::int64_t left = limit - (e.step_count() - start);
    std::int64_t chunk = std::min(to_check, std::max<std::int64_t>(left, 1));
    // While the load rises, one step at a time, each with its own load.
    if (ramp && ramp->rising_at(e.step_count())) {
      set_load_on(e.particles().fext_z, ramp->force, ramp_fraction(*ramp, e.step_count() + 1), ramp->loaded);
      chunk = 1;
    }
    e.run(chunk);
    const double overlap_seen = e.max_overlap();
    if (!(overlap_seen <= blowup_overlap * c.particle.diameter))
      check_stability(e, overlap_seen, e.kinetic_energy().total(), energy_bound);
    if (e.step_count() % every != 0) {
      if (e.step_count() - start >= limit) break;
      continue;
    }
    const double ke = e.kinetic_energy().total();
    check_stability(e, overlap_seen, ke, energy_bound);
    s.steps = e.step_count() - start;
    s.end_step = e.step_count();
    s.ke_per_particle = ke / n;
    s.max_force = e.max_force();
    if (hooks.progress)
      hooks.progress({stage, e.step_count(), s.steps, s.ke_per_particle, s.max_force, ke_tol});
    // The relax criterion holds only once the load stands at F_app.
    const bool rising = ramp && ramp->holds_criterion_at(e.step_count());
    if (!rising && s.ke_per_particle < ke_tol && s.max_force < pr.force_tol) return {s, true};
    if (hooks.at_check) hooks.at_check(e, stage, settle);
    if (s.steps >= limit) break;
  }
  // The state where the limit stopped it (which need not be a check).
  s.steps = e.step_count() - start;
  s.end_step = e.step_count();
  s.ke_per_particle = e.kinetic_energy().total() / n;
  s.max_force = e.max_force();
  return {s, false};
}

StageSummary damp_to_rest(Engine& e, const DemConfig& c, Stage stage, double ke_tol,
                          double energy_bound, const ProtocolHooks& hooks,
                          const StageSummary& settle, std::int64_t start, const LoadRamp* ramp) {
  const auto& pr = c.protocol;
  const RestOutcome r = damp_until_rest(e, c, stage, ke_tol, energy_bound, hooks, settle, start, pr.max_steps, ramp);
  if (r.at_rest) return r.summary;
  const StageSummary& s = r.summary;
  throw SimulationFailure(fmt::format(
      "{}: not at rest after dem.max_steps = {} steps (kinetic energy per particle {:.3g} mgd, "
      "tolerance {:.3g}; largest force {:.3g} mg, tolerance {:.3g})",
      stage_name(stage), pr.max_steps, s.ke_per_particle, ke_tol, s.max_force, pr.force_tol));
}

namespace {

// The perturb-and-relax half of the protocol (docs/model.md §5) from the
// settled state standing in the engine.
ProtocolResult relax_loaded(Engine& e, const DemConfig& c, const std::vector<long>& loaded,
                            const ProtocolHooks& hooks, double bound, ProtocolResult r) {
  const LoadRamp ramp = load_ramp(c, loaded, r.settle.end_step);
  // A ramped load starts from none: the settled state's own forces.
  if (ramp.steps > 0)
    std::fill(e.particles().fext_z.begin(), e.particles().fext_z.end(), 0.0);
  else
    apply_load(e.particles(), c, loaded);
  e.setup();
  r.relax = damp_to_rest(e, c, Stage::relax, c.protocol.relax_ke_tol, bound, hooks, r.settle,
                         r.settle.end_step, &ramp);
  e.setup();
  r.final_state = e.snapshot();
  return r;
}

}  // namespace

ProtocolResult run_protocol(Engine& e, const DemConfig& c, const std::vector<long>& loaded,
                            const ProtocolHooks& hooks, Stage from, ProtocolResult r,
                            bool resuming) {
  const double bound = kinetic_energy_bound(c, e.particles());
  if (from == Stage::settle) {
    if (!resuming) e.setup();
    r.settle = damp_to_rest(e, c, Stage::settle, c.protocol.settle_ke_tol, bound, hooks, {}, 0);
    // Forces of the recorded state at its full-step velocities, as the
    // deck's zero-step dump run computes them.
    e.setup();
    r.initial = e.snapshot();
    if (hooks.initial_recorded) hooks.initial_recorded(r.initial, r.settle);
    return relax_loaded(e, c, loaded, hooks, bound, std::move(r));
  }
  // A resumed relax: the ramp's load at each step follows from the global
  // step count, so a run resumed inside the ramp takes the same steps.
  const LoadRamp ramp = load_ramp(c, loaded, r.settle.end_step);
  r.relax = damp_to_rest(e, c, Stage::relax, c.protocol.relax_ke_tol, bound, hooks, r.settle,
                         r.settle.end_step, &ramp);
  e.setup();
  r.final_state = e.snapshot();
  return r;
}

ProtocolResult perturb_and_relax(Engine& e, const DemConfig& c, const std::vector<long>& loaded,
                                 const ProtocolHooks& hooks, ProtocolResult settled) {
  // The energy bound of a run from the lattice is the same to within the
  // settle's compaction (a fraction of a percent of it).
  return relax_loaded(e, c, loaded, hooks, kinetic_energy_bound(c, e.particles()), std::move(settled));
}

}  // namespace cvd::dem
