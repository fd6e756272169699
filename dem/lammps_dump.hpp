#pragma once
// Reading back LAMMPS text dumps (dump custom and dump local files, last
// snapshot in the file): the dumps a `cvd lammps` deck writes, so that
// LAMMPS states can be compared with cvd's and imported. Columns are found by
// their header names; every count, id and value is checked, and a file that
// is empty, truncated, binary or inconsistent is refused with its name and
// line (DumpError), never half-read.
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/snapshot.hpp"

namespace cvd::dem {

// A dump that cannot be read as what it claims: "FILE:LINE: what".
class DumpError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct DumpTable {
  std::string path;
  std::int64_t timestep = 0;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;  // every value finite
  std::vector<long> row_line;             // line of each row in the file
  long header_line = 0;                   // line of the ITEM: ATOMS / ENTRIES header
  // Column index by name; throws DumpError naming the header line when absent.
  std::size_t col(const std::string& name) const;
  bool has(const std::string& name) const;
  // "PATH:LINE: what" for row r.
  [[noreturn]] void fail(std::size_t r, const std::string& what) const;
};

// The last snapshot of a LAMMPS text dump (ATOMS or ENTRIES section).
DumpTable read_lammps_dump(const std::string& path);

// A dem::Snapshot from the three dumps of one stage written by the deck
// (<prefix>_atoms.dump, _pairs.dump, _walls.dump). The atoms dump needs the
// columns id x y z radius mass (vx.. omegax.. fx.. tqx.. are zero when
// absent); ids must be 1..N, each once, and become indices id-1.
Snapshot read_lammps_stage(const std::string& dir, const std::string& stage);

}  // namespace cvd::dem
