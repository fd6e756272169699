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
  // f is called once per node, from several threads at once (OpenMP): it
  // must be safe to call concurrently (the references are pure functions).
  RadialTable(const std::function<double(double)>& f, double r_max, double h, Parity parity = Parity::even);
  double operator()(double r) const { return (*this)(stencil(r)); }

  // Where r falls among the nodes and its 4 Lagrange weights: the part of
  // an interpolation that depends on r only. Tables of the same spacing and
  // size (one per depth, say) share it, so a map's radii are located once.
  struct Stencil {
    long first;        // node of the first weight (may be -1: the parity fills it)
    double weight[4];  // on nodes first .. first + 3
  };
  Stencil stencil(double r) const;
  double operator()(const Stencil& s) const;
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
