#pragma once
// The comparison of one run (docs/model.md §8): every measured map set beside
// its references, like with like, and every number of compare/metrics.json.
// Typed inputs (the app layer reads the files); typed results
// (compare/metrics.hpp) plus the reference fields the report draws.
#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/vec3.hpp"
#include "compare/base_force_smoothing.hpp"
#include "compare/config.hpp"
#include "compare/fit.hpp"
#include "compare/layer.hpp"
#include "compare/metrics.hpp"
#include "compare/profile.hpp"

namespace cvd::compare {

struct ComparisonSettings {
  double force = 1;     // F_app [mg]
  double z_load = 1;    // height of the load point (top particle centres) [d]
  double lx = 1, ly = 1;  // inner box sides [d]
  double nu = 0.25;     // Poisson ratio of the isotropic references (the scene's FEM nu)
  double omega = 1;     // CG kernel width [d]
  double cutoff = 3;    // CG kernel cutoff [omega] (the analytic layer is averaged with the same kernel)
  BaseCondition base = BaseCondition::bonded;  // the layer reference's base
  CompareConfig config;
};

// A measured map on a horizontal plane at height z.
struct PlaneMaps {
  std::string plane;  // grid name: base, layer_K
  double z = 0;
  std::optional<ScalarMap> dem;             // coarse-grained DEM sigma_zz
  std::map<std::string, ScalarMap> fem;     // FEM variant -> sigma_zz (fem, fem_lattice, fem_fitted)
  // The same FEM sigma_zz averaged with the CG kernel in 3-D (fem*/smoothed_<plane>.csv),
  // where the FEM stage wrote it; else the DEM is set beside an in-plane smoothing.
  std::map<std::string, ScalarMap> fem_smoothed;
};

struct BaseForceMaps {
  std::optional<ScalarMap> dem;             // cg/base_force.csv f_z (smoothed in the plane, see below)
  std::map<std::string, ScalarMap> fem;     // fem*/base_traction.csv t_z (nodal reaction / nodal area)
  // fem*/base_traction.csv f_z, the nodal reactions as point forces, where
  // written: smoothed with the DEM map's kernel onto its points (like with like).
  std::map<std::string, PointForces> fem_reactions;
};

// Side-wall normal stress (sigma_xx + sigma_yy)/2 on a vertical wall plane.
struct SideMaps {
  std::string name;  // side_xlo ...
  std::vector<double> a, z;                 // in-plane coordinate (y or x) and height
  std::vector<double> px, py;               // the points' x, y
  std::optional<std::vector<double>> dem;
  std::map<std::string, std::vector<double>> fem;
  // The same averaged with the CG kernel in 3-D (fem*/smoothed_<side>.csv), where written.
  std::map<std::string, std::vector<double>> fem_smoothed;
  // The wall-normal component alone (s_xx on an x wall, s_yy on a y wall), mean over the wall map.
  std::optional<double> dem_normal_mean;
  std::map<std::string, double> fem_normal_mean, fem_smoothed_normal_mean;
  // The wall's whole load measured without any smoothing, where the stage
  // summaries give it: the DEM's wall contact forces summed (the force of the
  // packing on the wall, final - initial, dem/summary.json wall_forces), and
  // each FEM variant's support reaction (the force of the wall on the solid,
  // fem*/summary.json reaction_force).
  std::optional<Vec3> dem_wall_force;
  std::map<std::string, Vec3> fem_reaction;
};

struct ComparisonInput {
  ComparisonSettings settings;
  PlaneMaps plane;
  BaseForceMaps base_force;
  std::vector<SideMaps> sides;
  std::map<std::string, DisplacementSamples> slice_displacement;  // source -> samples on y = 0
};

// A table the report draws, written as compare/<name>.csv.
struct OutputTable {
  std::string name;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> data;
};

struct ComparisonResult {
  ComparisonMetrics metrics;
  std::vector<OutputTable> tables;
  std::optional<double> fitted_nu;  // from the DEM displacements, else from the FEM
};

// With a clock, the seconds of its parts are counted on it (compare/part_clock.hpp:
// references, kernel_averaging, profiles, fits).
class PartClock;
ComparisonResult run_comparison(const ComparisonInput& input, PartClock* clock = nullptr);

}  // namespace cvd::compare
