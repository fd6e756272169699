#pragma once
// The `minimiser` and `auto` routes of a scene (docs/static_routes.md).
//
// minimiser: the settle is a static solve from the lattice under gravity,
// the response another from the settled state under the load. Each end state is then held by damped dynamics until the
// protocol's own rest criterion holds (kinetic energy and largest force
// below their tolerances at a check), which confirms it and leaves the
// engine exactly where dynamics would stand. A static solve that does not
// converge falls back to damped dynamics from the stage's start, and says so.
//
// The settle is FIRE (fire.hpp) from the lattice, after 100 t_c of damped
// dynamics when there is friction (the fall and its rebound decide which
// contacts slipped; static_route.cpp says why); the response Newton with
// the active set (minimiser.hpp) then FIRE for `minimiser`, FIRE then Newton
// for `auto` (the cheapest measured); dynamics when neither converges.
// With spread sizes (box.size_spread > 0) the settle is damped dynamics,
// for the reason spread_sizes_settle_reason gives (recorded in the settle
// stage of dem/summary.json). With vacancies it stays FIRE, and the stage
// records vacancies_settle_reason.
#include <functional>
#include <string>
#include <vector>

#include "dem/dem_output.hpp"
#include "dem/protocol.hpp"

namespace cvd::dem {

inline constexpr const char* spread_sizes_settle_reason =
    "spread sizes: the spheres fall from the expanded lattice into its gaps and which gaps they fill depends on "
    "the path (a disordered packing has many static states), so the settle is the reference's damped dynamics";

inline constexpr const char* vacancies_settle_reason =
    "vacancies: the spheres above a hole fall into it and FIRE's settled state is one static state of the "
    "disordered packing, not always the damped dynamics' (bench/static/RESULTS.md); route = \"dynamics\" gives "
    "the reference";

struct StaticRouteResult {
  ProtocolResult states;
  std::string reason;                          // why the response took the route it took
  std::vector<DemSummary::RouteStage> stages;  // settle, response
};

// `note` receives the lines a user should read (fall-backs).
StaticRouteResult run_static_route(Engine& e, const DemConfig& c, const std::vector<long>& loaded,
                                   const ProtocolHooks& hooks,
                                   const std::function<void(const std::string&)>& note);

// The response half alone, from a settled state standing in the engine at
// rest with no load (e.g. restored from another run's DIR/dem/settled.bin);
// `settled` holds its states and stages so far (the settle's, if any).
StaticRouteResult static_response_of_settled(Engine& e, const DemConfig& c, const std::vector<long>& loaded,
                                             const ProtocolHooks& hooks,
                                             const std::function<void(const std::string&)>& note,
                                             StaticRouteResult settled);

}  // namespace cvd::dem
