#pragma once
// Binary snapshot files (DIR/dem/initial.snap, final.snap): the exact state
// handed from the DEM to the later stages. Little-endian, versioned, with a
// checksum so that a truncated or corrupt file is refused, not half-read.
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

Snapshot read_snapshot(const std::string& path);

}  // namespace cvd::dem
