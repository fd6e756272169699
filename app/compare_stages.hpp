#pragma once
// The comparison and report stages as functions, so that `cvd run` and
// `cvd demo` call the same code as `cvd compare DIR` and `cvd report DIR`.
#include <nlohmann/json.hpp>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace cvd::app {

// Stage wall times measured by the caller (cvd run), seconds by stage name;
// they take precedence over the stage summaries' own figures.
using StageTimes = std::map<std::string, double>;

// Reads DIR (scene.resolved.toml, cg/, fem*/), writes DIR/compare/.
// Throws UsageError naming a missing or corrupt file (nothing written then).
void run_compare_stage(const std::string& dir, const StageTimes& times = {});

// A force sweep over run directories already compared: each run's F_B/F_app
// per source and the linear regime (docs/model.md §8, compare::linear_regime)
// of the DEM and each FEM variant. Throws InputFileError / json::exception
// on a missing or unexpected metrics.json.
nlohmann::json force_sweep_summary(const std::vector<std::string>& dirs, double tolerance);

// Reads DIR/compare/metrics.json and the tables it lists, writes DIR/report.html;
// returns its path. UsageError for missing/corrupt inputs, RunFailure if the
// chart script fails.
std::string run_report_stage(const std::string& dir);

}  // namespace cvd::app

#include "app/scene.hpp"

namespace cvd::app {

struct PipelineOptions {
  int fem_ranks = 1;        // > 1: the FEM stages run under mpirun with this many ranks
  bool fem_variants = true; // also the cubic (lattice) and the fitted-nu isotropic FEM
  bool keep_settled = false; // the DEM stage keeps DIR/dem/settled.bin (cvd dem --keep-settled)
  std::string settled_from;  // non-empty: the DEM stage starts from that run's settled state
  bool fit = false;          // also fit the isotropic and cubic constants in the box (cvd fit)
  bool lammps_states = false; // no DEM stage: `cvd cg` reads the dumps of a LAMMPS run in DIR
  // Non-empty: a run whose FEM stages (fem/, fem_lattice/, fem_fitted/) may
  // be scaled into this one's where it solved the same FEM scene but for
  // load.force (fem/linear_scaling.hpp); a stage it did not solve is solved.
  std::string fem_scaled_from;
};

// `cvd run` / `cvd demo`: DEM, coarse-graining, FEM (the scene's material,
// cubic from the lattice, isotropic with the nu fitted to the DEM
// displacements), comparison and report into DIR, each stage skipped when
// its results are already there. Returns the report's path ("" when the
// scene asks for none).
std::string run_pipeline(const Scene& scene, const std::string& dir, const PipelineOptions& options);

// The DEM displacement field near the central slice |y| < a/2 from
// DIR/dem/initial.snap and final.snap (response = final - initial); empty
// when the snapshots are absent. UsageError when they are corrupt.
struct DemDisplacement {
  bool present = false;
  std::vector<double> x, y, z, ux, uy, uz;
};
DemDisplacement dem_slice_displacement(const std::string& dir, const Scene& scene);

// nu fitted to the DEM displacements of DIR (nothing when there are none or
// no elastic fit exists).
std::optional<double> fitted_dem_nu(const std::string& dir, const Scene& scene, double* shear_modulus = nullptr);

// Why a fitted nu is not passed on to the fem_fitted variant; empty when it
// is. Only 0 <= nu < 0.5 is used: nu >= 0.5 is no compressible solid, and a
// negative effective nu from the confined-box offset fit (the demo gives
// about -0.06) is an artefact of fitting a half-space to a box with a fixed
// base (the FEM box itself, nu = 0.25, refits to 0.038 from -0.061), not a
// material worth an FEM run. metrics.json and the report say so.
std::string fitted_nu_refusal(double nu);

}  // namespace cvd::app
