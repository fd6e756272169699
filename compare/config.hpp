#pragma once
// Typed settings of the comparison stage (docs/model.md §8).
#include <string>

namespace cvd::compare {

enum class FitDepth { geometry, free };

struct CompareConfig {
  std::string plane = "base";   // map plane: "base" or "layer:K"
  FitDepth fit_depth = FitDepth::geometry;
  double profile_bin = 0.1;     // radial bin width of circular profiles [d]
  bool report = true;           // write report.html
};

}  // namespace cvd::compare
