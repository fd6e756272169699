#include "dem/static/linear_route.hpp"

#include <chrono>
#include <stdexcept>

namespace cvd::dem {

LinearRouteResult run_linear_route(Engine& e, const DemConfig& c, const std::vector<long>& loaded,
                                   const ProtocolHooks& hooks,
                                   const std::function<void(const std::string&)>& note) {
  // The settle of run_protocol, up to the recorded state.
  ProtocolResult settled;
  e.setup();
  settled.settle = damp_to_rest(e, c, Stage::settle, c.protocol.settle_ke_tol, kinetic_energy_bound(c, e.particles()),
                                hooks, {}, 0);
  e.setup();
  settled.initial = e.snapshot();
  if (hooks.initial_recorded) hooks.initial_recorded(settled.initial, settled.settle);
  return linear_response_of_settled(e, c, loaded, hooks, note, std::move(settled));
}

LinearRouteResult linear_response_of_settled(Engine& e, const DemConfig& c, const std::vector<long>& loaded,
                                             const ProtocolHooks& hooks,
                                             const std::function<void(const std::string&)>& note,
                                             ProtocolResult settled) {
  LinearRouteResult out;
  out.states = std::move(settled);
  const Snapshot& settled_state = out.states.initial;
  const auto start = std::chrono::steady_clock::now();
  std::vector<Vec3> load(settled_state.size(), Vec3{0, 0, 0});
  for (long p : loaded) load[p][2] = -c.load.force / static_cast<double>(loaded.size());
  try {
    out.response = linear_response(settled_state, c, load);
    if (!out.response.active_set_converged)
      out.fallback_reason = "the active set still changed after " +
                            std::to_string(out.response.active_set_rounds) + " solves";
  } catch (const std::runtime_error& err) {
    out.fallback_reason = err.what();
  }
  out.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (out.fallback_reason.empty()) {
    out.states.final_state = apply_response(settled_state, out.response);
    return out;
  }
  // Beyond the linear regime (docs/static_routes.md): damped dynamics from the settled
  // state, which the engine still holds.
  note("dem: the linear response failed (" + out.fallback_reason + "); falling back to damped dynamics");
  out.states = perturb_and_relax(e, c, loaded, hooks, std::move(out.states));
  return out;
}

}  // namespace cvd::dem
