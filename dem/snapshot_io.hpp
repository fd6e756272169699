#pragma once
// Binary snapshot files (DIR/dem/initial.snap, final.snap): the exact state
// handed from the DEM to the later stages. Little-endian, versioned, with a
// checksum so that a truncated or corrupt file is refused, not half-read.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "dem/config.hpp"
#include "dem/snapshot.hpp"

namespace cvd::dem {

// A snapshot file that is missing, truncated, corrupt or of another version.
class SnapshotReadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Writes to PATH.tmp and renames, so PATH is either absent or complete.
void write_snapshot(const std::string& path, const Snapshot& snapshot);
// The same, its header recording `scene_hash` (the scene the state belongs
// to, docs/run_directory.md) in place of snapshot.scene_hash: a state the
// engine took is written as its scene's without a copy of its arrays.
void write_snapshot(const std::string& path, const Snapshot& snapshot, std::uint64_t scene_hash);

Snapshot read_snapshot(const std::string& path);

}  // namespace cvd::dem
