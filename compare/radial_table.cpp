#include "compare/radial_table.hpp"

#include <cmath>
#include <stdexcept>

namespace cvd::compare {

RadialTable::RadialTable(const std::function<double(double)>& f, double r_max, double h, Parity parity)
    : h_(h), parity_(parity) {
  if (!(h > 0) || !(r_max >= 0)) throw std::invalid_argument("RadialTable: bad range");
  const long n = static_cast<long>(std::ceil(r_max / h)) + 3;  // two nodes beyond r_max for the stencil
  values_.resize(static_cast<std::size_t>(n) + 1);
  // Each node is independent (an expensive reference costs a Hankel
  // integral per node), so the nodes are shared among threads; the values do
  // not depend on the thread count.
#pragma omp parallel for schedule(dynamic, 4)
  for (long i = 0; i <= n; ++i) values_[static_cast<std::size_t>(i)] = f(h * static_cast<double>(i));
}

double RadialTable::at(long i) const {
  if (i >= 0) return values_[static_cast<std::size_t>(i)];
  const double v = values_[static_cast<std::size_t>(-i)];
  return parity_ == Parity::even ? v : -v;
}

RadialTable::Stencil RadialTable::stencil(double r) const {
  r = std::abs(r);
  const long last = static_cast<long>(values_.size()) - 1;
  if (r > h_ * static_cast<double>(last)) throw std::out_of_range("RadialTable: radius beyond the table");
  const long i = std::min(last - 2, static_cast<long>(std::floor(r / h_)));
  const double t = r / h_ - static_cast<double>(i);  // in [0, 1] between nodes i and i+1
  // Lagrange weights on nodes i-1, i, i+1, i+2 (t measured from node i).
  return {i - 1,
          {-t * (t - 1) * (t - 2) / 6, (t + 1) * (t - 1) * (t - 2) / 2, -(t + 1) * t * (t - 2) / 2,
           (t + 1) * t * (t - 1) / 6}};
}

double RadialTable::operator()(const Stencil& s) const {
  if (s.first + 3 >= static_cast<long>(values_.size()))
    throw std::out_of_range("RadialTable: stencil of another, smaller table");
  const long i = s.first + 1;
  return s.weight[0] * at(i - 1) + s.weight[1] * at(i) + s.weight[2] * at(i + 1) + s.weight[3] * at(i + 2);
}

}  // namespace cvd::compare

namespace cvd::compare {
namespace {
// Lagrange weights of the 4 nodes s0..s0+3 at position t (in node units).
void weights4(double t, long s0, double w[4]) {
  for (int a = 0; a < 4; ++a) {
    double l = 1;
    for (int b = 0; b < 4; ++b)
      if (b != a) l *= (t - static_cast<double>(s0 + b)) / static_cast<double>(a - b);
    w[a] = l;
  }
}
long stencil_start(double t, long n) { return std::max(0L, std::min(n - 4, static_cast<long>(std::floor(t)) - 1)); }
}  // namespace

RadialDepthTable::RadialDepthTable(const std::function<double(double, double)>& f, double r_lo, double r_hi,
                                   double z_lo, double z_hi, double h)
    : r0_(r_lo), z0_(z_lo), h_(h) {
  if (!(h > 0) || r_hi < r_lo || z_hi < z_lo) throw std::invalid_argument("RadialDepthTable: bad range");
  nr_ = std::max(4L, static_cast<long>(std::ceil((r_hi - r_lo) / h)) + 1);
  nz_ = std::max(4L, static_cast<long>(std::ceil((z_hi - z_lo) / h)) + 1);
  v_.resize(static_cast<std::size_t>(nr_ * nz_));
  for (long j = 0; j < nz_; ++j)
    for (long i = 0; i < nr_; ++i)
      v_[static_cast<std::size_t>(i + nr_ * j)] = f(r0_ + h * static_cast<double>(i), z0_ + h * static_cast<double>(j));
}

double RadialDepthTable::operator()(double r, double zeta) const {
  const double tr = (r - r0_) / h_, tz = (zeta - z0_) / h_;
  if (tr < -1e-9 || tz < -1e-9 || tr > static_cast<double>(nr_ - 1) + 1e-9 || tz > static_cast<double>(nz_ - 1) + 1e-9)
    throw std::out_of_range("RadialDepthTable: point outside the table");
  const long i0 = stencil_start(tr, nr_), j0 = stencil_start(tz, nz_);
  double wr[4], wz[4];
  weights4(tr, i0, wr);
  weights4(tz, j0, wz);
  double s = 0;
  for (int b = 0; b < 4; ++b)
    for (int a = 0; a < 4; ++a) s += wr[a] * wz[b] * v_[static_cast<std::size_t>(i0 + a + nr_ * (j0 + b))];
  return s;
}

}  // namespace cvd::compare
