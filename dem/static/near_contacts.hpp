#pragma once
// Pairs and particle-wall pairs of a settled snapshot that do not touch but
// lie within a small gap of each other: the contacts a response may close
// (docs/static_routes.md). Found by a cell list over the snapshot's positions, not the
// engine's neighbour list: the linear route works on a Snapshot alone (a
// restored or test state has no engine), and its gap threshold comes from
// the solved displacements, which may exceed the engine's skin.
#include <vector>

#include "dem/config.hpp"
#include "dem/snapshot.hpp"

namespace cvd::dem {

struct NearPair {
  long i = 0, j = 0;  // i < j
  double gap = 0;     // |x_i - x_j| - (R_i + R_j) > 0 [d]
};

struct NearWall {
  long i = 0;
  int wall = 0;      // dem::Wall index
  double gap = 0;    // distance of the centre from the plane - R_i > 0 [d]
  Vec3 branch{};     // from the nearest point of the plane to the centre
};

struct NearContacts {
  std::vector<NearPair> pairs;
  std::vector<NearWall> walls;
};

// Every non-touching pair and particle-wall pair of `s` with 0 < gap <=
// max_gap; pairs and wall pairs already in s.contacts / s.wall_contacts are
// left out.
NearContacts near_contacts(const Snapshot& s, const DemConfig& config, double max_gap);

}  // namespace cvd::dem
