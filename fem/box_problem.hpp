#pragma once
// The elastic problem of a scene's box (docs/model.md §7), from the typed
// configs: the box of the DEM scene with the height of its load point, the
// wall conditions from the DEM walls' friction, the material, the load disc.
#include <string>
#include <vector>

#include "dem/config.hpp"
#include "fem/config.hpp"
#include "fem/elastic_box.hpp"
#include "fem/materials.hpp"

namespace cvd::fem {

// FEM box height: the DEM load point (the centres of the top particles, where
// F_app acts) above the base, dem::derive(...).top_height, so that the base
// lies at the same depth below the load in both models. The DEM packing
// extends d/2 higher; that top layer of grains is not part of the continuum.
BoxSize box_of(const dem::DemConfig& dem);

// A wall is bonded (u = 0) where the DEM wall has friction, sliding (u.n = 0)
// where it has none, unless fem.base / fem.sides say otherwise.
FaceCondition face_condition(WallCondition requested, double wall_friction);

// The contact network behind fem.material = "lattice": the scene's contact
// law with the tangential stiffness its contacts carry (lattice_parameters).
LatticeParameters lattice_network(const dem::DemConfig& dem);

// Throws MaterialError for a stiffness that is not positive definite.
// `msh_file` is the gmsh mesh when config.mesh is gmsh (made by the caller).
ElasticProblem box_problem(const dem::DemConfig& dem, const FemConfig& config,
                           const std::string& msh_file, std::vector<std::string>& warnings);

}  // namespace cvd::fem
