#pragma once
// The `linear` route of a scene (dem.route = "linear"): settle by damped
// dynamics (the reference), then replace the perturb-and-relax stage by one
// linear-response solve. The final state is the settled one plus the
// first-order increments, so every later stage reads it as it reads a
// dynamics run; its distance from the dynamics answer is what
// tests/static/linear_response_test.cpp and bench/static/ measure.
#include "dem/protocol.hpp"
#include "dem/static/linear_response.hpp"

namespace cvd::dem {

struct LinearRouteResult {
  ProtocolResult states;   // initial = settled, final_state = settled + response
  LinearResponse response;
  double solve_seconds = 0;
};

LinearRouteResult run_linear_route(Engine& e, const DemConfig& c, const std::vector<long>& loaded,
                                   const ProtocolHooks& hooks);

// The response half alone, about a settled state (`settled.initial`, e.g.
// restored from another run's DIR/dem/settled.bin); `settled.relax` is kept.
LinearRouteResult linear_response_of_settled(const DemConfig& c, const std::vector<long>& loaded,
                                             ProtocolResult settled);

}  // namespace cvd::dem
