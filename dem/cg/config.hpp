#pragma once
// Typed settings of the coarse-graining stage (docs/model.md §6).
#include <vector>

namespace cvd::cg {

struct CgConfig {
  double omega = 1.0;          // kernel width [d]; std. deviation is omega/sqrt(2)
  double cutoff = 3.0;         // kernel truncated at cutoff*omega, renormalised
  double spacing = 0.1;        // grid spacing [d]
  bool base = true;            // the base plane z = 0
  std::vector<int> layers;     // horizontal planes through layer k from the top
  std::vector<double> heights; // horizontal planes at these z [d]
  bool side_walls = false;     // the four vertical wall planes
  bool central_slice = true;   // the vertical plane y = 0
  bool kinetic = false;        // add the kinetic stress term
  bool density = false;        // also write the mass density field
  std::vector<double> omega_sweep;  // widths for the plateau check; empty = none
  int threads = 0;             // 0 = all cores
};

}  // namespace cvd::cg
