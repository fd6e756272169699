#pragma once
// The coarse-graining stage on two snapshots (docs/model.md §5-§6): every
// requested grid (dem/cg/grid.hpp) and wall map, initial and final, and the
// omega sweep. Values only; cg_output writes them.
#include <functional>
#include <string>
#include <vector>

#include "dem/cg/cg_output.hpp"
#include "dem/cg/coarse_grain.hpp"
#include "dem/cg/config.hpp"
#include "dem/cg/grid.hpp"
#include "dem/cg/wall_force.hpp"
#include "dem/config.hpp"
#include "dem/snapshot.hpp"

namespace cvd::cg {

struct GridFields {
  Grid grid;
  Fields initial, final_state;
};

struct WallFields {
  WallMap initial, final_state;
};

struct StageResult {
  std::vector<GridFields> grids;
  std::vector<WallFields> walls;  // base, then the side walls when asked
  std::vector<SweepRow> sweep;
};

CgOptions options_of(const CgConfig& cg);

// The wall-map planes: the base, and the four side walls when cg.side_walls.
std::vector<std::pair<int, Grid>> wall_planes(const CgConfig& cg, const dem::DemConfig& dem);

// Peak, width and integral of the base sigma_zz response at one omega.
SweepRow base_response_measure(const dem::Snapshot& initial, const dem::Snapshot& final_state,
                               const Grid& base, double omega, const CgConfig& cg,
                               const std::function<void(double)>& fraction = {});

// progress(what) is called before each piece of work; fraction(f), if
// given, now and then during a grid's coarse-graining with the fraction of
// that piece done (from one thread).
StageResult run_stage(const dem::Snapshot& initial, const dem::Snapshot& final_state, const CgConfig& cg,
                      const dem::DemConfig& dem,
                      const std::function<void(const std::string&)>& progress = {},
                      const std::function<void(double)>& fraction = {});

}  // namespace cvd::cg
