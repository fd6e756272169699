#pragma once
// Reading back the dumps a `cvd lammps` deck writes (text dump custom and
// dump local files, last snapshot in the file), so that LAMMPS states can be
// compared with cvd's and imported.
#include <string>
#include <vector>

#include "dem/snapshot.hpp"

namespace cvd::dem {

struct DumpTable {
  std::int64_t timestep = 0;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  // Column index by name; throws when absent.
  std::size_t col(const std::string& name) const;
};

// The last snapshot of a LAMMPS text dump (ATOMS or ENTRIES section).
DumpTable read_lammps_dump(const std::string& path);

// A dem::Snapshot from the three dumps of one stage written by the deck
// (<prefix>_atoms.dump, _pairs.dump, _walls.dump; LAMMPS ids become indices).
Snapshot read_lammps_stage(const std::string& dir, const std::string& stage);

}  // namespace cvd::dem
