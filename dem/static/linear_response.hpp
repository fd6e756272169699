#pragma once
// The linear-response route (docs/static_routes.md): the static response of a settled
// packing to a small extra load, from the stiffness of its contact network
// instead of damped dynamics. The stiffness is the linearised contact law
// of dem/contact_stiffness.hpp over the contacts of the settled snapshot and
// the near contacts a response closes (dem/static/near_contacts.hpp), in
// translations and rotations; the symmetric part is factorised (CHOLMOD) and
// the small non-symmetric geometric terms are taken in by defect correction.
// Beyond the first solve the network is piecewise linear: contacts open,
// close from gaps and slide; the load is applied in increments along that
// path (the quasi-static path), each solved with an active set.
#include <string>
#include <vector>

#include "dem/config.hpp"
#include "dem/snapshot.hpp"

namespace cvd::dem {

struct LinearResponse {
  std::vector<Vec3> displacement, rotation;  // per particle [d], [rad]
  // The increments of every contact force of the settled snapshot (same
  // order, same branches and points, force = change of f_ij), then the near
  // contacts that closed (force = their whole force, branch and point after
  // the response).
  std::vector<PairContact> contacts;
  std::vector<WallContact> wall_contacts;
  long settled_contacts = 0, settled_wall_contacts = 0;  // how many of each list are the snapshot's
  long dofs = 0;             // unknowns solved for (last solve)
  long sticking = 0, sliding = 0;  // settled pair + wall contacts with and without tangential stiffness
  long rattlers = 0;         // particles without contacts (held fixed; last solve)
  int corrections = 0;       // defect-correction sweeps (last solve)
  double residual = 0;       // |K u - f| / |f| of the full system (worst solve)
  std::string factorisation; // which solver factorised the symmetric part
  // The active set: solves and factorisations made over all increments,
  // whether every increment settled, the load increments taken (halved ones
  // included), and at the end: contacts of the settled state that are open
  // and that slide, near contacts that closed, and the near contacts watched.
  int active_set_rounds = 0;
  int factorisations = 0;
  int increments = 0;
  bool active_set_converged = true;
  long opened = 0, slid = 0, closed = 0, candidates = 0;
  // Contacts held at their status of the start of an increment because they
  // cycled (summed over increments; their violation is left).
  long frozen = 0;
};

// What a contact that closes from a gap during an increment carries
// tangentially in that increment (its history starts at zero when it
// closes). after_closure: k_t times the fraction of the increment after the
// closure (the tangential motion is taken proportional to the normal
// approach); none: no tangential spring until the next increment.
enum class ClosingTangent { after_closure, none };

struct LinearOptions {
  // Open the contacts the answer puts in tension, close near contacts it
  // pushes together, let those beyond the Coulomb cone slide, and solve
  // again, until no contact changes (off: the plain linear answer about the
  // settled network, one solve).
  bool active_set = true;
  // Load increments (the quasi-static path): each is solved about the state
  // the previous one reached, starting from its active set.
  int load_steps = 1;
  int max_rounds = 12;     // solves per increment before it is halved
  int max_halvings = 4;    // an increment split more often than this fails
  int max_solves = 120;    // over all increments
  // Changes of status per round: the contacts whose violation is at least
  // this fraction of the worst one (the worst violators first).
  double worst_fraction = 0.5;
  // A violation (tension, penetration, excess over the cone) or a lagged
  // force (a sliding cap) matters above this fraction of the total load.
  double relative_force_tol = 1e-9;
  // Near contacts: pairs and walls within this gap [d] of touching in the
  // settled state are watched; 0: twice the largest displacement of the
  // first solve (no relative approach can exceed it), widened if a later
  // solve moves further.
  double near_gap = 0;
  bool near_contacts = true;
  ClosingTangent closing_tangent = ClosingTangent::after_closure;
  // A sliding contact keeps k_t across its slip (the consistent tangent of
  // the Coulomb cap: its force turns with the motion); off: no tangential
  // stiffness, its force set along the trial of the previous solve (the
  // lagged-cap rule, which converges slowly).
  bool sliding_tangent = true;
};

// Solves K u = f for the extra external forces `load` (one per particle,
// [mg]) about the state `settled`, with the active set of `options`. Throws
// std::runtime_error with the reason when the network is singular or the
// correction does not converge. The increments of opened contacts take
// their whole force away; those of sliding ones leave mu F_n.
LinearResponse linear_response(const Snapshot& settled, const DemConfig& config,
                               const std::vector<Vec3>& load, const LinearOptions& options = {});

// The state reached by adding the response to the settled one: positions
// moved, contact forces incremented, closed near contacts added (the
// piecewise-linear final state).
Snapshot apply_response(const Snapshot& settled, const LinearResponse& response);

}  // namespace cvd::dem
