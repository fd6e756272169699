#pragma once
// The elastic problem of a scene's box (docs/model.md §7), from a neutral
// description of the box (BoxScene: no DEM types) and the FEM settings: the
// wall conditions from the walls' friction, the material, the load disc.
#include <array>
#include <string>
#include <vector>

#include "fem/config.hpp"
#include "fem/elastic_box.hpp"
#include "fem/materials.hpp"

namespace cvd::fem {

// What the FEM takes from the granular scene, in its own terms.
struct BoxScene {
  // Lengths, and the height of the load point above the base: F_app acts at
  // the top centre (0, 0, height), the centres of the top particles, so the
  // base lies at the same depth below the load in both models. The packing
  // extends d/2 higher; that top layer of grains is not part of the continuum.
  BoxSize box;
  double load_force = 1.0;  // F_app [mg]
  // Friction coefficient of each wall, indexed by BoundaryId (index 0 and
  // the top unused): a wall with friction holds the solid bonded.
  std::array<double, 7> wall_friction{};
  // The contact law behind fem.material = "lattice".
  double kn = 0, kt = 0, mu = 0, diameter = 1;
};

// A wall is bonded (u = 0) where the DEM wall has friction, sliding (u.n = 0)
// where it has none, unless fem.base / fem.sides say otherwise.
FaceCondition face_condition(WallCondition requested, double wall_friction);

// The contact network behind fem.material = "lattice": the scene's contact
// law with the tangential stiffness its contacts carry (lattice_parameters).
LatticeParameters lattice_network(const BoxScene& scene);

// Throws MaterialError for a stiffness that is not positive definite.
// `msh_file` is the gmsh mesh when config.mesh is gmsh (made by the caller).
ElasticProblem box_problem(const BoxScene& scene, const FemConfig& config, const std::string& msh_file,
                           std::vector<std::string>& warnings);

}  // namespace cvd::fem
