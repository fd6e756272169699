#pragma once
// Measures of a base map used by the omega sweep (docs/model.md §8): the
// circular average about the load axis x = y = 0, its peak and its full
// width at half maximum.
#include <vector>

#include "dem/cg/grid.hpp"

namespace cvd::cg {

struct RadialProfile {
  std::vector<double> r;      // bin centres (mean radius of the points in the bin)
  std::vector<double> value;  // mean value in the bin
};

// Bins of width `bin` in r = sqrt(x^2 + y^2) about the axis; empty bins dropped.
RadialProfile radial_profile(const Grid& plane, const std::vector<double>& values, double bin);

// Full width at half maximum: twice the outermost radius where the profile
// falls through half its maximum (linear interpolation); 0 if it never does.
double full_width_half_max(const RadialProfile& p);

double profile_peak(const RadialProfile& p);

}  // namespace cvd::cg
