#pragma once
// The work a scene asks of each stage, estimated before anything runs: the
// particles of the DEM, the coarse-graining's grid points, the FEM's cells
// and degrees of freedom, the comparison's profile bins, and the memory they
// need. A scene whose stage would need more memory than the limit (the
// machine's physical memory, or less with `cvd --max-memory`) is refused by
// the scene parser with exit 2, naming the key that drives the estimate
// (docs/run_directory.md, "Budget check"). The estimates are deliberately
// rough (a factor of two either way): they exist to refuse requests that are
// orders of magnitude beyond the machine, not to predict a run's footprint.
#include <string>
#include <vector>

#include "app/scene.hpp"

namespace cvd::app {

struct WorkItem {
  std::string key;       // the scene key that drives it (box.layers, cg.spacing, ...)
  std::string quantity;  // "particles", "grid points", "FEM cells", "FEM degrees of freedom", ...
  double count = 0;
  double bytes = 0;      // memory it needs
};

struct StageEstimate {
  std::string stage;  // dem, cg, fem, compare (each a separate process)
  std::vector<WorkItem> items;
  double bytes() const;
  // The item needing the most memory: the one a refusal blames.
  const WorkItem& largest() const;
};

std::vector<StageEstimate> estimate_stages(const Scene& scene);

// The memory a stage may use [bytes]: the smaller of the physical memory and
// the limit set by set_memory_limit (cvd --max-memory, CVD_MAX_MEMORY).
double memory_limit();
void set_memory_limit(double bytes);
// Whether memory_limit() is the one set (not the physical memory).
bool memory_limit_is_set();
// "1.5 GiB", "12 TiB": a byte count for messages.
std::string format_bytes(double bytes);

}  // namespace cvd::app
