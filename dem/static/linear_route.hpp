#pragma once
// The `linear` route of a scene (dem.route = "linear"): settle by damped
// dynamics (the reference), then replace the perturb-and-relax stage by the
// linear-response solves (with the active set of linear_response.hpp); when
// they fail or their active set does not settle, damped dynamics from the
// settled state gives the response, and the summary says so. The final
// state is the settled one plus the increments along the piecewise-linear
// path (near contacts that closed added), so every later stage reads it as
// it reads a dynamics run; its distance from the dynamics answer is what
// tests/static/linear_response_test.cpp, linear_path_test.cpp and
// bench/static/ measure.
#include <functional>
#include <string>

#include "dem/protocol.hpp"
#include "dem/static/linear_response.hpp"

namespace cvd::dem {

struct LinearRouteResult {
  ProtocolResult states;   // initial = settled, final_state = settled + response
  LinearResponse response;
  double solve_seconds = 0;
  // Why the linear answer was not used and damped dynamics gave the
  // response instead (the solve failed or its active set did not settle);
  // empty when it was used.
  std::string fallback_reason;
};

// `note` receives the lines a user should read (the fall-back).
LinearRouteResult run_linear_route(Engine& e, const DemConfig& c, const std::vector<long>& loaded,
                                   const ProtocolHooks& hooks,
                                   const std::function<void(const std::string&)>& note);

// The response half alone, about the settled state standing in the engine
// (`settled.initial`; e.g. restored from another run's DIR/dem/settled.bin).
LinearRouteResult linear_response_of_settled(Engine& e, const DemConfig& c, const std::vector<long>& loaded,
                                             const ProtocolHooks& hooks,
                                             const std::function<void(const std::string&)>& note,
                                             ProtocolResult settled);

}  // namespace cvd::dem
