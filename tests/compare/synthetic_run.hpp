#pragma once
// A run directory written in the documented formats (docs/output.md)
// from known fields, so that `cvd compare` / `cvd report` can be tested
// before, and independently of, the DEM, CG and FEM stages:
//   DEM (cg/)   = 1.3 x the coarse-grained Boussinesq on the base, base force
//                 0.9 x point Boussinesq, side walls 1.1 x Boussinesq,
//                 slice displacements Boussinesq with nu 0.2, G 50;
//   FEM (fem/)  = point Boussinesq, displacements nu 0.25, G 0.4;
//   fem_lattice = 0.95 x point Boussinesq.
// Every stage summary (dem/, cg/, fem/, fem_lattice/) records the scene's
// content hash, as the stages write it.
#include <string>

namespace cvd::compare::testing {

struct SyntheticRun {
  double force = 0.8;
  double dem_factor = 1.3, dem_base_force_factor = 0.9, dem_side_factor = 1.1, lattice_factor = 0.95;
  double dem_nu = 0.2, dem_g = 50, fem_nu = 0.25, fem_g = 0.4;
  std::string name = "synthetic";  // the scene's name (a TOML basic string's content)
};

// The scene text (tiny: 3 x 3 lattice constants, 4 layers, side walls on).
std::string synthetic_scene_toml(double force, const std::string& name = "synthetic");

void write_synthetic_run(const std::string& dir, const SyntheticRun& run = {});

}  // namespace cvd::compare::testing
