#pragma once
// A recorded state of the packing: what the DEM writes before and after the
// perturbation and what the coarse-graining reads (docs/model.md §5-§6).
// Plain data; reading and writing it is the job of the I/O files.
#include <array>
#include <cstdint>
#include <vector>

#include "common/vec3.hpp"

namespace cvd::dem {

// A particle-particle contact, listed once. force is f_ij, the force on i
// from j; branch is r_ij = x_i - x_j; point is the contact point.
struct PairContact {
  std::int32_t i = 0, j = 0;
  Vec3 force{}, branch{}, point{};
  bool sliding = false;  // at the Coulomb limit this step
};

// A particle-wall contact. force is the force on the particle; branch runs
// from the contact point to the particle centre (docs/model.md §6).
struct WallContact {
  std::int32_t i = 0;
  std::int32_t wall = 0;  // index into dem::Wall
  Vec3 force{}, branch{}, point{};
  bool sliding = false;
};

struct Snapshot {
  double time = 0;
  std::int64_t step = 0;
  // One entry per particle, in the same order in every snapshot of a run.
  std::vector<Vec3> position, velocity, omega, force, torque;
  std::vector<double> radius, mass;
  std::vector<PairContact> contacts;
  std::vector<WallContact> wall_contacts;
  // The content hash of the scene the state was computed for (app/scene.hpp
  // scene_hash); 0 when not recorded (version 1 files, hand-made states).
  std::uint64_t scene_hash = 0;
  std::size_t size() const { return position.size(); }
};

}  // namespace cvd::dem
