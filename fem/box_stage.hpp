#pragma once
// The FEM stage as one step (docs/model.md §7, docs/fem.md): the elastic
// problem of the scene's box, its mesh, the solve, the stress at the
// coarse-graining's grid points and its kernel average on every grid that
// has one, the base traction and the ParaView pieces, each file written into
// the stage directory as it is made (docs/output.md). Collective: every rank
// calls it, rank 0 writes the text files. The caller owns the run directory
// (its lock, the partial directory and its commit), writes summary.json from
// the result and prints what it says.
#include <functional>
#include <string>
#include <vector>

#include "fem/box_problem.hpp"
#include "fem/config.hpp"
#include "fem/elastic_box.hpp"
#include "fem/output.hpp"

namespace cvd::fem {

// A grid of the coarse-graining (dem/cg/grid.hpp) as the FEM sees it: the
// stem of its files, its plane and its points in the order the files list them.
struct StageGrid {
  std::string name;
  PlanarGrid plane;
  std::vector<Vec3> points;
};

struct BoxStageRequest {
  BoxScene scene;
  FemConfig config;
  std::vector<StageGrid> grids;
  double omega = 0, cutoff = 0;  // the CG kernel's width and truncation (docs/model.md §6)
  bool vtk = true;               // write solution.pvtu
  std::string gmsh;              // the gmsh executable, for config.mesh = gmsh
  // The warnings already given (the scene's); they head the summary's list.
  std::vector<std::string> warnings;
};

struct BoxStageNotes {
  std::function<void(const std::string&)> progress;  // the solver's steps, one line each (rank 0)
  std::function<void(const std::string&)> warning;   // each warning not given before (rank 0)
};

struct BoxStageResult {
  ElasticProblem problem;  // as solved: the sizes fem.accuracy chose, "auto" resolved
  SolveReport report;
  SummaryInfo info;        // all but the scene hash, which is the run directory's
};

// Writes into `dir`: box.geo and box.msh (gmsh meshes), <grid>.csv for every
// grid, slice_y0_displacement.csv, smoothed_<grid>.csv for the grids with a
// kernel average, base_traction.csv and solution.pvtu (request.vtk).
// Throws MaterialError for a stiffness that is not positive definite,
// GmshError when gmsh fails (on every rank), SolverFailure when the solve or
// a sample fails (its message names the grid).
BoxStageResult run_box_stage(const BoxStageRequest& request, const std::string& dir, const BoxStageNotes& notes);

// The problem's graded box mesh by gmsh (meshes/box.geo, or $CVD_MESH_DIR's)
// into problem.mesh.msh_file, as the stage makes it (and the fit in the box
// too): rank 0 runs gmsh; every rank learns whether it worked, so that no
// rank waits forever, and throws GmshError if not.
void make_gmsh_mesh(const ElasticProblem& problem, const std::string& gmsh, int rank);

}  // namespace cvd::fem
