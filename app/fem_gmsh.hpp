#pragma once
// The scene's graded box mesh by gmsh (meshes/box.geo), as the FEM stages
// and the fit make it: rank 0 meshes, every rank learns whether it worked.
#include <string>

#include "fem/elastic_box.hpp"

namespace cvd::app {

// gmsh on the problem's box and element sizes into `msh` (box.geo written
// beside it unless $CVD_MESH_DIR gives one). Throws RunFailure on every rank
// when gmsh fails.
void make_gmsh_mesh(const fem::ElasticProblem& problem, const std::string& msh, int rank);

}  // namespace cvd::app
