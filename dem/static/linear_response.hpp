#pragma once
// The linear-response route (issue 7): the static response of a settled
// packing to a small extra load, from the stiffness of its contact network
// instead of damped dynamics. The stiffness is the linearised contact law
// of dem/contact_stiffness.hpp over every pair and wall contact of the
// settled snapshot, in translations and rotations; the symmetric part is
// factorised (CHOLMOD) and the small non-symmetric geometric terms are
// taken in by defect correction.
#include <string>
#include <vector>

#include "dem/config.hpp"
#include "dem/snapshot.hpp"

namespace cvd::dem {

struct LinearResponse {
  std::vector<Vec3> displacement, rotation;  // per particle [d], [rad]
  // The increments of every contact force of the settled snapshot (same
  // order, same branches and points, force = change of f_ij).
  std::vector<PairContact> contacts;
  std::vector<WallContact> wall_contacts;
  long dofs = 0;             // unknowns solved for
  long sticking = 0, sliding = 0;  // pair + wall contacts with and without tangential stiffness
  long rattlers = 0;         // particles without contacts (held fixed)
  int corrections = 0;       // defect-correction sweeps
  double residual = 0;       // |K u - f| / |f| of the full system
  std::string factorisation; // which solver factorised the symmetric part
  // The active set: solves made, and whether the last one changed nothing;
  // contacts of the settled state that opened, and that slid.
  int active_set_rounds = 0;
  bool active_set_converged = true;
  long opened = 0, slid = 0;
};

struct LinearOptions {
  // Open the contacts the answer puts in tension and let those beyond the
  // Coulomb cone slide, and solve again, until no contact changes (off: the
  // plain linear answer about the settled network).
  bool active_set = true;
  int max_rounds = 10;  // 2 on the 7 box at 0.01-1 mg; a set that has not settled by then rarely does
  // A sliding contact's force has settled when it moves by less than this
  // fraction of the total load between solves.
  double relative_force_tol = 1e-9;
};

// Solves K u = f for the extra external forces `load` (one per particle,
// [mg]) about the state `settled`, with the active set of `options`. Throws
// std::runtime_error with the reason when the network is singular or the
// correction does not converge. The increments of opened contacts take
// their whole force away; those of sliding ones leave mu F_n.
LinearResponse linear_response(const Snapshot& settled, const DemConfig& config,
                               const std::vector<Vec3>& load, const LinearOptions& options = {});

// The state reached by adding the response to the settled one: positions
// moved, contact forces incremented (the first-order final state).
Snapshot apply_response(const Snapshot& settled, const LinearResponse& response);

}  // namespace cvd::dem
