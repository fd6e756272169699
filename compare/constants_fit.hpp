#pragma once
// Elastic constants fitted in the box itself (docs/comparison.md "Fitted
// constants"): the solid whose FEM response in the DEM's box best
// reproduces the DEM's base-force map and central-slice displacements.
// The FEM is a callback (one solve per candidate), so this file holds only
// the misfit, the closed-form scale and the optimiser.
#include <array>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace cvd::compare {

// What a candidate must reproduce, on fixed points: the base-force map
// [mg/d^2] and the slice displacements (u_x, u_z of every point, flattened) [d].
struct FitTarget {
  std::vector<double> base;
  std::vector<double> displacement;
};

// A candidate's response at the same points for the applied load, solved at
// unit scale (E = 1 for an isotropic solid, C11 = 1 for a cubic one). The
// stresses of a traction-loaded solid do not depend on the scale; the
// displacements go as 1/scale.
struct FitResponse {
  std::vector<double> base;
  std::vector<double> displacement;
};

// The misfit of a response (docs/comparison.md "Fitted constants"):
//   m_b^2 = ||b - b_DEM||^2 / ||b_DEM||^2,
//   m_u^2 = min over s of ||s u_1 - u_DEM||^2 / ||u_DEM||^2,  s = <u_1, u_DEM> / <u_1, u_1>,
//   misfit = sqrt((m_b^2 + m_u^2) / 2),
// and the scale 1/s (E or C11) that the displacements ask for. An empty
// displacement target leaves m_u out (misfit = m_b).
struct ScaledMisfit {
  double misfit = 0, base = 0, displacement = 0;
  double scale = 0;  // E or C11 [mg/d^2]; 0 without displacements
};
ScaledMisfit scaled_misfit(const FitTarget& target, const FitResponse& response);

// The best single ratio (nu of an isotropic solid) in [lo, hi]: a coarse scan
// of scan_points values, then Brent's minimisation (Boost.Math) in the
// bracket around the scan's best, to `tolerance` in the ratio. Every solve
// is kept; the flatness of the misfit around the best is given by the range
// of the ratio where the misfit stays within 10 % of the best (interpolated
// between the solves) and by the curvature of misfit^2 from the parabola
// through the best and its two nearest solves.
struct OneRatioFit {
  double best = 0;
  ScaledMisfit at_best;
  double within_10_percent_lo = 0, within_10_percent_hi = 0;  // ratio range with misfit <= 1.1 best
  double curvature = 0;  // d^2 (misfit^2) / d ratio^2 at the best
  std::vector<std::pair<double, ScaledMisfit>> solves;  // sorted by the ratio
};
using OneRatioResponse = std::function<FitResponse(double ratio)>;
OneRatioFit fit_one_ratio(const OneRatioResponse& solve, const FitTarget& target, double lo, double hi,
                          int scan_points = 7, double tolerance = 1e-3);

// Two ratios (C12/C11 and C44/C11 of a cubic solid): the best of a coarse
// scan_points x scan_points grid over [lo, hi]^2, then Levenberg-Marquardt
// (Eigen's, MINPACK's algorithm, forward-difference Jacobian with steps of
// 1e-4 of the ratios) on the residual vector whose squared norm is
// misfit^2. Flatness from the Gauss-Newton curvature of misfit^2 at the best,
// H = 2 J^T J (docs/comparison.md): for each ratio the half-range
// sqrt(0.42 misfit^2 / H_ii) over which the misfit rises by 10 % with the
// other ratio held.
struct TwoRatioFit {
  std::array<double, 2> best{};
  ScaledMisfit at_best;
  std::array<double, 2> within_10_percent_half_range{};
  std::array<std::array<double, 2>, 2> curvature{};  // d^2 (misfit^2) / d ratio_i d ratio_j
  int solves = 0;
  int optimiser_status = 0;  // Eigen::LevenbergMarquardtSpace::Status
};
// `admissible` says whether a pair may be solved (a positive-definite
// solid); outside it the residual is large, so the optimiser steps back.
using TwoRatioResponse = std::function<FitResponse(const std::array<double, 2>& ratios)>;
TwoRatioFit fit_two_ratios(const TwoRatioResponse& solve, const FitTarget& target,
                           const std::function<bool(const std::array<double, 2>&)>& admissible,
                           std::array<double, 2> lo, std::array<double, 2> hi, int scan_points = 3);

// The fit's answer re-solved in a second discretisation of the same box
// (docs/comparison.md "Locking check"): the fit solves every candidate in
// the displacement formulation, which locks for nearly incompressible
// solids, so its best is solved once more in the mixed formulation and,
// when asked, polished there by a few Levenberg-Marquardt steps (Eigen's, as
// fit_two_ratios, from the fit's best). `ratios` are the fit's own (nu, or
// C12/C11 and C44/C11); `solve` responds in the check's discretisation.
using RatiosResponse = std::function<FitResponse(const std::vector<double>& ratios)>;
struct DiscretisationCheck {
  std::vector<double> fitted;      // the fit's best ratios
  ScaledMisfit in_fit;             // their misfit in the fit's discretisation
  ScaledMisfit checked;            // the same ratios in the check's discretisation
  // The polish (polish_solves > 0): the best ratios the check's
  // discretisation reached, their misfit and the Levenberg-Marquardt status.
  std::vector<double> polished;
  ScaledMisfit at_polished;
  int optimiser_status = 0;
  int solves = 0;                  // in the check's discretisation, the check's own included
  // The fit's flatness as the band the check is measured against: the +10 %
  // of the fit's best misfit that bounds its within-10 % ranges, and those
  // ranges (lo, hi per ratio).
  double misfit_allowance = 0;
  std::vector<std::array<double, 2>> ratio_ranges;
  // |checked - in_fit| > misfit_allowance, or a polished ratio outside its range.
  bool discretisation_limited = false;
};
// polish_solves: the most solves the Levenberg-Marquardt polish may spend
// (0: the check's one solve only). `admissible` bounds the polish.
DiscretisationCheck check_discretisation(const RatiosResponse& solve, const FitTarget& target,
                                         const std::vector<double>& fitted, const ScaledMisfit& in_fit,
                                         const std::vector<std::array<double, 2>>& ratio_ranges,
                                         const std::function<bool(const std::vector<double>&)>& admissible,
                                         int polish_solves);

}  // namespace cvd::compare
