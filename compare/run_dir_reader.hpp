#pragma once
// Gathers a comparison's inputs from a run directory (docs/design.md contract):
// cg/<plane>.csv, cg/base_force.csv, cg/side_*.csv, and for each FEM variant
// directory present (fem, fem_lattice, fem_fitted) its <plane>.csv,
// base_traction.csv, side_*.csv and slice_y0_displacement.csv. A file that
// is required and missing, or present and corrupt, raises InputFileError
// naming it.
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "compare/comparison.hpp"
#include "compare/part_clock.hpp"
#include "compare/verdict.hpp"

namespace cvd::compare {

struct RunDirLayout {
  std::string dir;
  std::string plane_grid = "base";  // base or layer_K
  bool fem_required = true;         // fem.enabled: DIR/fem/ must exist
  bool side_walls = false;          // cg.side_walls: side_*.csv must exist
  // Points of each of the scene's sampling grids by name (base, layer_K,
  // side_*): a table on a grid must hold exactly that many rows, so that a
  // file cut at a row boundary or made for another scene is refused.
  std::map<std::string, std::size_t> grid_points;
};

// The FEM variants looked for, in this order.
extern const std::vector<std::string> fem_variants;  // fem, fem_lattice, fem_fitted

// Reads everything; settings are copied into the result's settings.
ComparisonInput read_comparison_input(const RunDirLayout& layout, const ComparisonSettings& settings);

// Writes OUT/<table>.csv for every table and OUT/metrics.json (each under a
// temporary name, then renamed; metrics last). OUT becomes DIR/compare: the
// metrics name the tables as compare/<table>.csv. With a clock, the tables'
// writing is counted as its part "writing" and every part's seconds go into
// timings_seconds.compare_parts. metrics.json holds the run's verdict
// (compare/verdict.hpp), which is also returned.
std::optional<Verdict> write_comparison(const std::string& out, const ComparisonResult& result, RunRecord run,
                                        PartClock* clock = nullptr);

}  // namespace cvd::compare
