#pragma once
// Reading and writing the comparison's files in the run directory (the
// contract in docs/design.md, docs/output.md). The only files of compare/ that touch
// the file system. A missing, empty or corrupt file raises InputFileError
// naming the file (and the line), which the command line turns into exit 2.
#include <nlohmann/json.hpp>

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/atomic_file.hpp"
#include "compare/fit.hpp"
#include "compare/profile.hpp"

namespace cvd::compare {

class InputFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A CSV file with a header line naming its columns and one row of numbers
// per line (the stage files: x,y,z,s_xx,...; x,y,f_z; x,y,z,u_x,u_y,u_z).
struct Table {
  std::string path;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> data;  // data[column][row]
  std::size_t rows() const { return data.empty() ? 0 : data[0].size(); }
  const std::vector<double>& column(const std::string& name) const;  // throws InputFileError
};

// Reads PATH and checks that its header is exactly `expected` (in order).
// Every value must be a finite number; at least one row.
Table read_table(const std::string& path, const std::vector<std::string>& expected);

// The same with any one of several headers (a file that gained a column);
// the error names the first.
Table read_table_one_of(const std::string& path, const std::vector<std::vector<std::string>>& accepted);

extern const std::vector<std::string> stress_columns;        // x,y,z,s_xx,s_yy,s_zz,s_xy,s_xz,s_yz
extern const std::vector<std::string> displacement_columns;  // x,y,z,u_x,u_y,u_z
// fem*/base_traction.csv: x,y,t_z,f_z (with the nodal reaction f_z), or x,y,t_z (older files).
extern const std::vector<std::vector<std::string>> base_traction_headers;

// The map of one column of a stress table on its points (x, y); for a
// horizontal plane all z agree (checked, 1e-6 d) and are returned in z.
ScalarMap stress_map(const Table& t, const std::string& column, double* z = nullptr);
DisplacementSamples displacements(const Table& t);

// A JSON file (stage summaries). Throws InputFileError when unreadable.
nlohmann::json read_json(const std::string& path);

// Writes under PATH.tmp and renames, so PATH is absent or complete.
using cvd::write_text_atomically;
// CSV with a header; all columns the same length.
void write_table(const std::string& path, const std::vector<std::string>& columns,
                 const std::vector<std::vector<double>>& data);

}  // namespace cvd::compare
