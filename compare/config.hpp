#pragma once
// Typed settings of the comparison stage (docs/model.md §8).
#include <string>

namespace cvd::compare {

enum class FitDepth { geometry, free };

struct CompareConfig {
  std::string plane = "base";   // map plane: "base" or "layer:K"
  FitDepth fit_depth = FitDepth::geometry;
  double profile_bin = 0.1;     // radial bin width of circular profiles [d]
  // Shape class four-fold: maximum off the axis and the cos 4 theta amplitude
  // on its circle at least this (compare/anisotropy.hpp).
  double four_fold_threshold = 0.1;
  bool report = true;           // write report.html
};

}  // namespace cvd::compare
