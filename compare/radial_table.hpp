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

namespace cvd::compare {

// f(r, zeta) tabulated on [r_lo, r_hi] x [z_lo, z_hi] at spacing h in both
// and interpolated with 4 x 4-point Lagrange polynomials (stencils shifted
// inwards at the edges): the coarse-grained references on a vertical wall,
// where every point has its own radius and depth.
class RadialDepthTable {
 public:
  RadialDepthTable(const std::function<double(double, double)>& f, double r_lo, double r_hi, double z_lo,
                   double z_hi, double h);
  double operator()(double r, double zeta) const;

 private:
  double r0_, z0_, h_;
  long nr_, nz_;
  std::vector<double> v_;  // v_[i + nr j] = f(r0 + i h, z0 + j h)
};

}  // namespace cvd::compare
