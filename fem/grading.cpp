#include "fem/grading.hpp"

#include <algorithm>
#include <cmath>

namespace cvd::fem {

std::vector<double> graded_half_steps(double length, double h0, double h1, double w, double q) {
  std::vector<double> steps;
  double pos = 0, h = h0;
  const double eps = 1e-9 * length;
  while (pos < length - eps) {
    double step = pos < w - eps ? h0 : std::min(h * q, h1);
    if (pos >= w - eps) h = step;
    // The last step takes whatever is left (between 0.5 and 1.5 steps).
    if (length - pos < 1.5 * step) step = length - pos;
    steps.push_back(step);
    pos += step;
  }
  return steps;
}

double graded_half_step_count(double length, double h0, double h1, double w, double q) {
  // The loop of graded_half_steps, step by step up to the uniform part.
  double count = 0, pos = 0, h = h0;
  const double eps = 1e-9 * length;
  while (pos < length - eps) {
    double step = pos < w - eps ? h0 : std::min(h * q, h1);
    if (pos >= w - eps) h = step;
    if (length - pos < 1.5 * step) return count + 1;
    if (pos >= w - eps && step == h1) {
      // From here every step is h1 while at least 1.5 h1 is left, m of
      // them, and the last takes the rest (between 0.5 and 1.5 h1).
      const double m = std::floor((length - pos - 1.5 * h1) / h1) + 1;
      return count + m + 1;
    }
    count += 1;
    pos += step;
  }
  return count;
}

std::vector<double> graded_side_steps(double side, double h0, double h1, double w, double q) {
  const auto half = graded_half_steps(side / 2, h0, h1, w, q);
  std::vector<double> steps(half.rbegin(), half.rend());
  steps.insert(steps.end(), half.begin(), half.end());
  return steps;
}

double vertical_element_size(double element_size, double height, double requested) {
  if (requested > 0) return requested;
  return std::min(element_size, height / 12);
}

std::vector<double> graded_height_steps(double height, double h0, double h1, double w, double q) {
  const auto down = graded_half_steps(height, h0, h1, w, q);
  return std::vector<double>(down.rbegin(), down.rend());
}

}  // namespace cvd::fem
