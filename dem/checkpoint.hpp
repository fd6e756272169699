#pragma once
// Checkpoints of a DEM run: the engine's full state (particles, forces,
// neighbour lists with their contact histories, the positions of the last
// list build) and where the protocol stands, so that a run killed at any
// point and started again continues to the same final state bit for bit.
// Binary, native doubles; written to a temporary name and renamed.
#include <cstdint>
#include <string>

#include "dem/engine.hpp"
#include "dem/protocol.hpp"

namespace cvd::dem {

struct Checkpoint {
  std::string scene;  // resolved scene text; a checkpoint of another scene is refused
  Stage stage = Stage::settle;
  StageSummary settle;  // when stage == relax
  std::int64_t step = 0;
  Particles particles;
  NeighbourList::State lists;
};

Checkpoint capture_checkpoint(const Engine& e, const std::string& scene, Stage stage,
                              const StageSummary& settle);
void restore_checkpoint(Engine& e, const Checkpoint& c);

void write_checkpoint(const std::string& path, const Checkpoint& c);
// Throws std::runtime_error on a truncated or foreign file.
Checkpoint read_checkpoint(const std::string& path);

}  // namespace cvd::dem
