#pragma once
// Checkpoints of a DEM run: the engine's full state (particles, forces,
// neighbour lists with their contact histories, the positions of the last
// list build) and where the protocol stands, so that a run killed at any
// point and started again continues to the same final state bit for bit.
// Binary, native doubles, closed by a checksum (dem/binary_file.hpp);
// written to a temporary name and renamed. A checkpoint that is truncated,
// bit-flipped or holds an index out of range is refused on reading.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "dem/engine.hpp"
#include "dem/protocol.hpp"

namespace cvd::dem {

// A checkpoint file that is missing, truncated, corrupt or of another version.
class CheckpointReadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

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
// Throws CheckpointReadError on a missing, truncated, corrupt or foreign
// file, or one whose lists index particles that do not exist.
Checkpoint read_checkpoint(const std::string& path);

}  // namespace cvd::dem
