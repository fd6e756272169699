#include "dem/static/linear_route.hpp"

#include <chrono>

namespace cvd::dem {

LinearRouteResult run_linear_route(Engine& e, const DemConfig& c, const std::vector<long>& loaded,
                                   const ProtocolHooks& hooks) {
  // The settle alone: the protocol with no load ends its relax stage at the
  // first check, the state already being at rest.
  DemConfig settle_only = c;
  settle_only.load.force = 0;
  LinearRouteResult out;
  out.states = run_protocol(e, settle_only, loaded, hooks);
  return linear_response_of_settled(c, loaded, std::move(out.states));
}

LinearRouteResult linear_response_of_settled(const DemConfig& c, const std::vector<long>& loaded,
                                             ProtocolResult settled) {
  LinearRouteResult out;
  out.states = std::move(settled);
  const Snapshot& settled_state = out.states.initial;
  const auto start = std::chrono::steady_clock::now();
  std::vector<Vec3> load(settled_state.size(), Vec3{0, 0, 0});
  for (long p : loaded) load[p][2] = -c.load.force / static_cast<double>(loaded.size());
  out.response = linear_response(settled_state, c, load);
  out.states.final_state = apply_response(settled_state, out.response);
  out.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace cvd::dem
