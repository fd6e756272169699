#pragma once
// The numbers of DIR/compare/metrics.json as typed records: the comparison
// (compare/comparison.cpp) fills them, compare/metrics_json.cpp holds the
// one list of their keys (to_json and from_json from the same field list),
// and every C++ reader (cvd study, the force sweep, the tests) reads the file
// back through them. docs/comparison.md "metrics.json" gives every key with
// its unit and meaning; the definitions are docs/model.md §8.
//
// Conventions of the fields below:
//  - std::optional<T> of a key that is always written: null where undefined
//    (a width that is never reached, a number that is not finite);
//  - std::optional<T> of a key written only where it applies: absent
//    otherwise (which of the two, the field list in metrics_json.cpp says);
//  - std::optional<std::optional<Misfit>>: written only where it applies,
//    and null there when the two profiles share no radius.
// Forces are in mg, lengths in d, stresses in mg/d^2; ratios are plain.
#include <nlohmann/json.hpp>

#include <array>
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "compare/anisotropy.hpp"
#include "compare/fit.hpp"
#include "compare/profile.hpp"
#include "compare/verdict.hpp"

namespace cvd::compare {

using OptionalMisfit = std::optional<Misfit>;  // null where the profiles share no radius

struct MetricsSettings {
  double force = 0, z_load = 0, lx = 0, ly = 0, nu = 0, omega = 0, profile_bin = 0, profile_range = 0;
  std::string fit_depth, layer_base;
  double four_fold_threshold = 0;
  std::string anisotropy_definition, convention;
};

// The four-fold numbers of a map on its circle (compare/anisotropy.hpp).
struct AnisotropyMetrics {
  AnisotropyCircle circle;
  std::optional<FourFold> four_fold;  // absent where too few map points lie near the circle
};

struct WidthAtFraction {
  double fraction = 0;
  std::optional<double> width, width_reference, width_ratio;
};

struct FreeDepthFit {
  double depth = 0, fitted_force = 0, fitted_force_over_applied = 0, relative_residual = 0;
};

// A map's circular profile against its like reference's profile.
struct ProfileMetrics {
  std::string reference;  // boussinesq, boussinesq_cg
  Shape shape;
  std::optional<double> fwhm, fwhm_reference, width_ratio;
  double fwhm_boussinesq_formula = 0;
  std::optional<double> width_ratio_formula;
  double fitted_force = 0, fitted_force_over_applied = 0, fit_relative_residual = 0, fit_depth = 0;
  std::optional<AnisotropyMetrics> anisotropy;       // where the map itself was analysed
  std::optional<std::string> width_ratio_null_because;  // with width_at_fraction, where the FWHM is undefined
  std::optional<WidthAtFraction> width_at_fraction;
  std::optional<FreeDepthFit> free_depth_fit;        // compare.fit_depth = "free"
};

// ---- plane ----
struct ReferenceShape {
  std::optional<double> fwhm;
  Shape shape;
};

// An FEM map averaged with the CG kernel (in 3-D or in the plane) beside the DEM.
struct SmoothedPlaneMetrics {
  std::optional<double> fwhm;
  Shape shape;
  AnisotropyMetrics anisotropy;
  std::optional<Misfit> dem_misfit;  // null where the points differ
  double dem_to_fem_ratio = 0;
};

struct PlaneSourceMetrics {
  ProfileMetrics profile;  // its keys at this level
  std::optional<std::map<std::string, Misfit>> misfit;  // reference map -> misfit (same points only)
  std::optional<double> point_reference_fit;            // DEM: F_B against the point Boussinesq
  std::optional<SmoothedPlaneMetrics> smoothed_3d, smoothed_in_plane;  // FEM beside a DEM map
  std::optional<std::string> smoothing;
  std::optional<OptionalMisfit> dem_profile_misfit;
};

struct PlaneMetrics {
  std::string plane;
  double z = 0, depth = 0, fwhm_boussinesq_formula = 0;
  // Absent when the plane has no map at all.
  std::optional<std::map<std::string, ReferenceShape>> references;
  std::optional<std::map<std::string, PlaneSourceMetrics>> sources;
};

// ---- base force ----
struct BaseForceProfileMetrics {
  ProfileMetrics profile;  // its keys at this level
  double integral = 0, integral_over_applied = 0, layer_fit = 0;
  OptionalMisfit layer_profile_misfit;
  std::optional<std::map<std::string, Misfit>> misfit;  // like with like: boussinesq_cg, layer_cg
  std::optional<bool> like_with_like;                    // point_references: false
  std::optional<OptionalMisfit> dem_profile_misfit;      // FEM
  std::optional<bool> dem_profile_misfit_like_with_like; // raw FEM traction: false
  std::optional<double> reaction_sum_over_applied;       // smoothed FEM reactions
  std::optional<Misfit> dem_misfit;                      // smoothed FEM reactions
  std::optional<double> dem_to_fem_ratio;                // smoothed FEM reactions
};

struct BaseForceSourceMetrics {
  BaseForceProfileMetrics own;  // its keys at this level
  std::optional<BaseForceProfileMetrics> point_references;  // DEM, where smoothed
  std::optional<BaseForceProfileMetrics> smoothed;          // FEM nodal reactions smoothed
};

struct BaseForceMetrics {
  double depth = 0;
  std::optional<std::map<std::string, double>> references;  // reference -> integral_over_applied
  std::optional<std::string> smoothing, smoothing_skipped_because;
  std::optional<std::map<std::string, BaseForceSourceMetrics>> sources;
};

// ---- side walls ----
struct WallLoad {
  double normal_per_area = 0, vertical_over_applied = 0;
};

struct SmoothedWallMetrics {
  double mean = 0;
  std::optional<double> mean_normal_stress;
  std::optional<Misfit> dem_misfit;
};

struct WallSourceMetrics {
  double mean = 0;
  std::optional<Misfit> misfit_boussinesq_cg;  // DEM
  Misfit misfit_boussinesq;
  std::optional<Misfit> dem_misfit;            // FEM, same points
  std::optional<double> mean_normal_stress;
  std::optional<WallLoad> wall_contact_load;   // DEM
  std::optional<WallLoad> support_reaction_load;  // FEM
  std::optional<SmoothedWallMetrics> smoothed_3d;  // FEM
};
using SideWallMetrics = std::map<std::string, WallSourceMetrics>;  // source -> numbers

// ---- slice displacements ----
struct SliceFitMetrics {
  std::optional<std::string> error;  // the fit failed: nothing else is written
  ElasticFit fit;                    // with the rigid offset
  double exclude_radius = 0;
  ElasticFit without_offset;         // nu, shear_modulus, relative_residual written
};

struct ArrowsFrom {
  double nu = 0, shear_modulus = 0;
};

struct DisplacementMetrics {
  std::map<std::string, SliceFitMetrics> sources;  // written as keys of "displacement"
  std::optional<ArrowsFrom> boussinesq_arrows_from;
};

// Everything run_comparison measures.
struct ComparisonMetrics {
  MetricsSettings settings;
  PlaneMetrics plane;
  BaseForceMetrics base_force;
  std::map<std::string, SideWallMetrics> side_walls;
  DisplacementMetrics displacement;
};

// ---- what the command line adds about the run ----
struct SceneRecord {
  struct Box {
    int nx = 0, ny = 0, layers = 0;
    double lx = 0, ly = 0;
  };
  std::string name, source;
  long particles = 0;
  Box box;
  double top_centre_height = 0, load_force = 0;
  int load_particles = 0;
  double mu = 0, mu_base = 0, kn = 0, kt = 0, t_c_pair = 0, restitution_pair = 0, dt = 0, fem_nu = 0, cg_omega = 0;
  std::optional<double> fitted_nu;
};

struct FemConstants {
  std::string material;
  double C11 = 0, C12 = 0, C44 = 0;
  std::optional<nlohmann::json> lattice;  // fem*/summary.json "lattice", copied
};

struct FemFittedRecord {
  double fitted_nu = 0;
  bool run = false;
  std::optional<std::string> skipped_because;
};

// timings_seconds: stage -> seconds, and the comparison's own parts.
struct Timings {
  std::map<std::string, double> stages;
  // "compare_parts": seconds of the comparison stage's parts (reading, profiles, ...).
  std::optional<std::map<std::string, double>> compare_parts;
};

struct RunRecord {
  SceneRecord scene;
  Timings timings_seconds;
  std::map<std::string, nlohmann::json> versions;      // tool -> version (string or number)
  std::map<std::string, std::string> fem_labels;       // FEM variant -> material
  std::map<std::string, FemConstants> fem_constants;   // FEM variant -> constants solved with
  std::optional<nlohmann::json> fitted_in_box;         // fit/summary.json, copied
  std::optional<FemFittedRecord> fem_fitted;
  std::optional<std::string> scene_hash;  // the scene's content hash (docs/run_directory.md)
};

struct TableFile {
  std::string path;
  std::vector<std::string> columns;
};

// The whole file.
struct MetricsFile {
  ComparisonMetrics comparison;  // its keys at the top level
  RunRecord run;                 // its keys at the top level
  std::map<std::string, TableFile> files;  // table -> compare/<table>.csv
  std::optional<Verdict> verdict;          // absent where no continuum was measured
};

// JSON of each record (compare/metrics_json.cpp), found by nlohmann through ADL.
#define CVD_METRICS_DECLARE(Type)          \
  void to_json(nlohmann::json& j, const Type& s);    \
  void from_json(const nlohmann::json& j, Type& s);
CVD_METRICS_DECLARE(Misfit)
CVD_METRICS_DECLARE(Shape)
CVD_METRICS_DECLARE(AnisotropyMetrics)
CVD_METRICS_DECLARE(MetricsSettings)
CVD_METRICS_DECLARE(WidthAtFraction)
CVD_METRICS_DECLARE(FreeDepthFit)
CVD_METRICS_DECLARE(ProfileMetrics)
CVD_METRICS_DECLARE(ReferenceShape)
CVD_METRICS_DECLARE(SmoothedPlaneMetrics)
CVD_METRICS_DECLARE(PlaneSourceMetrics)
CVD_METRICS_DECLARE(PlaneMetrics)
CVD_METRICS_DECLARE(BaseForceProfileMetrics)
CVD_METRICS_DECLARE(BaseForceSourceMetrics)
CVD_METRICS_DECLARE(BaseForceMetrics)
CVD_METRICS_DECLARE(WallLoad)
CVD_METRICS_DECLARE(SmoothedWallMetrics)
CVD_METRICS_DECLARE(WallSourceMetrics)
CVD_METRICS_DECLARE(SliceFitMetrics)
CVD_METRICS_DECLARE(ArrowsFrom)
CVD_METRICS_DECLARE(DisplacementMetrics)
CVD_METRICS_DECLARE(SceneRecord::Box)
CVD_METRICS_DECLARE(SceneRecord)
CVD_METRICS_DECLARE(FemConstants)
CVD_METRICS_DECLARE(FemFittedRecord)
CVD_METRICS_DECLARE(Timings)
CVD_METRICS_DECLARE(RunRecord)
CVD_METRICS_DECLARE(TableFile)
CVD_METRICS_DECLARE(ComparisonMetrics)
CVD_METRICS_DECLARE(ContinuumMisfit)
CVD_METRICS_DECLARE(Verdict)
CVD_METRICS_DECLARE(MetricsFile)
#undef CVD_METRICS_DECLARE

// DIR/compare/metrics.json read through the records; InputFileError (naming
// the file and the key) when it is missing or does not hold this schema.
MetricsFile read_metrics(const std::string& path);

}  // namespace cvd::compare
