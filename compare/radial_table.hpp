#pragma once
// An axisymmetric function tabulated on 0 <= r <= r_max at spacing h and
// interpolated with 4-point Lagrange polynomials (error ~ h^4 f''''/24), so
// that an expensive reference (a Hankel integral per radius) can be set on
// every point of a map. The function's parity about r = 0 fills the points
// left of the axis.
#include <functional>
#include <vector>

namespace cvd::compare {

class RadialTable {
 public:
  enum class Parity { even, odd };
  RadialTable(const std::function<double(double)>& f, double r_max, double h, Parity parity = Parity::even);
  double operator()(double r) const;
  double r_max() const { return h_ * static_cast<double>(values_.size() - 1); }

 private:
  double at(long i) const;  // value at node i, using the parity for i < 0
  std::vector<double> values_;
  double h_;
  Parity parity_;
};

}  // namespace cvd::compare
