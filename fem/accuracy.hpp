#pragma once
// Element sizes from a requested accuracy of the base stress (fem.accuracy,
// docs/fem.md "Error model"). One mesh family, scaled by s: far from the
// load element_size = 0.8256 H s (8 s d on the 14-layer box, H = 9.69 d),
// under the load load_element_size = 0.0516 H s (0.5 s d there), through
// the height vertical_element_size = (H/12) s: every size in units of H. Its base-peak error against the
// analytic bonded layer (bench/fem/RESULTS.md "Error model") was measured
// for Q1 and Q2 at nu = 0.25 and fitted as
//   e(s) = max(e_0, C s^p),
// e_0 the level below which refining did not lower it (on the 40 d box the
// walls at 2 H and the elements' shape keep it there); the sizes are those
// of the largest s whose e(s) meets the request, within the measured range
// of s. The load element scales with H like the others (also above the
// load radius), so that on the 14-layer box the sizes are those the model
// was measured on. Holding it at the load radius instead made a costlier
// mesh that missed the request there (40 d box at 1 %: 103275 DOFs and
// -1.9 %, against 27753 and -0.3 %): graded from 0.5 d, the height's last
// element, merged into the base, grew to 2.8 d. Between the measured
// scales the error is not smooth in s (that merge again): bench/fem/
// RESULTS.md "Error model" lists a miss on a smaller box. The mixed
// formulation (Q2-Q1) uses Q2's model: on the s = 1 mesh its base peak is
// within 1 % at every nu measured.
// Header only (no deal.II): the scene parser and the FEM both call it.
#include <algorithm>
#include <cmath>

namespace cvd::fem {

struct ErrorModel {
  double coefficient = 0, exponent = 1;  // e(s) = max(floor, C s^p)
  double floor = 0;
  double smallest_scale = 0, largest_scale = 0;  // the measured range of s
};

// The fitted models (bench/fem/RESULTS.md "Error model"), each above its
// measured points: Q1 converges slowly on this family (its elements are
// flat, 10:1, far from the load), Q2 sits below 0.5 % up to s = 2.
inline ErrorModel base_peak_error_model(bool quadratic) {
  // Q2 at s = 1, 2, 3, 4: +0.40 %, +0.45 %, +0.90 %, +3.39 %; the line
  // through s = 2 and 4 (above the s = 3 point), the floor at s = 2.
  if (quadratic) return {0.00060, 2.9, 0.0045, 1.0, 4.0};
  // Q1 at s = 1, 0.5, 0.25: +10.2 %, +7.8 %, +4.5 %; the slope between 1 and
  // 0.5, the shallowest, so that the model is above every point measured.
  return {0.102, 0.38, 0.0, 0.25, 1.0};
}

struct AccuracySizes {
  double scale = 1;
  double element_size = 1, load_element_size = 0.25, vertical_element_size = 0;
  double predicted_error = 0;  // e(scale)
  // The request lies outside what was measured: below the floor or finer
  // than the finest scale (not met: the finest scale is used), or looser
  // than the coarsest scale gives (met with room: the coarsest is used).
  bool limited = false;
};

inline AccuracySizes sizes_for_accuracy(double accuracy, const ErrorModel& m, double height) {
  AccuracySizes a;
  double s = std::pow(accuracy / m.coefficient, 1.0 / m.exponent);
  a.limited = s < m.smallest_scale || s > m.largest_scale || accuracy < m.floor;
  // Below the floor refining does not help (measured): the finest scale measured.
  s = s < m.smallest_scale || accuracy < m.floor ? m.smallest_scale : std::min(s, m.largest_scale);
  a.scale = s;
  a.element_size = 0.8256 * height * s;
  a.load_element_size = std::min(0.0516 * height * s, a.element_size);  // 0.5 d / 9.69 d
  a.vertical_element_size = height / 12 * s;
  a.predicted_error = std::max(m.floor, m.coefficient * std::pow(s, m.exponent));
  return a;
}

}  // namespace cvd::fem
