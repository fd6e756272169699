#pragma once
// The verdict of a run (docs/model.md §10): which continuum describes the
// DEM's response, in words, from stated thresholds. The measure is the
// relative L2 misfit of the DEM's coarse-grained base-force map against each
// continuum's base force averaged with the same kernel (like with like,
// docs/comparison.md "What is set beside what"). A continuum is isotropic
// (Boussinesq, the elastic layer, the isotropic FEM solids) or anisotropic
// (the cubic FEM solids); the verdict names the best of each kind:
//   isotropic    the best isotropic continuum is within `within`;
//   anisotropic  no isotropic one is, the best anisotropic one is;
//   approximate  none is within `within`, the best of all within `fails`;
//   none         no continuum within `fails`.
#include <map>
#include <optional>
#include <string>

namespace cvd::compare {

struct ComparisonMetrics;  // compare/metrics.hpp, which holds a Verdict
struct RunRecord;

// The stated thresholds (docs/model.md §10).
inline constexpr double verdict_within = 0.05;
inline constexpr double verdict_fails = 0.20;

enum class VerdictClass { isotropic, anisotropic, approximate, none };
std::string to_string(VerdictClass c);

struct ContinuumMisfit {
  std::string continuum;  // a key of Verdict::misfits
  double misfit = 0;
};

struct Verdict {
  VerdictClass verdict_class = VerdictClass::none;
  std::string text;
  double within = verdict_within, fails = verdict_fails;
  std::string measure;
  std::map<std::string, double> misfits;  // continuum -> misfit, only those the run has
  std::optional<ContinuumMisfit> best_isotropic, best_anisotropic, best;
};

// The continua a verdict weighs and the name each is reported by:
// boussinesq, layer, fem, fem_lattice, fem_fitted, fitted_isotropic, fitted_cubic.
std::string continuum_label(const std::string& continuum);
bool continuum_is_isotropic(const std::string& continuum, const RunRecord& run);

// Each continuum's misfit as the run measured it (a continuum the run does
// not have is left out; one whose misfit is not finite too).
std::map<std::string, double> continuum_misfits(const ComparisonMetrics& m, const RunRecord& run);

// The verdict from the misfits; empty where there are none. Its JSON is
// written with the rest of metrics.json (compare/metrics_json.cpp).
std::optional<Verdict> judge(const std::map<std::string, double>& misfits, const RunRecord& run,
                             double within = verdict_within, double fails = verdict_fails);

}  // namespace cvd::compare
