#include "compare/radial_table.hpp"

#include <cmath>
#include <stdexcept>

namespace cvd::compare {

RadialTable::RadialTable(const std::function<double(double)>& f, double r_max, double h, Parity parity)
    : h_(h), parity_(parity) {
  if (!(h > 0) || !(r_max >= 0)) throw std::invalid_argument("RadialTable: bad range");
  const long n = static_cast<long>(std::ceil(r_max / h)) + 3;  // two nodes beyond r_max for the stencil
  values_.resize(static_cast<std::size_t>(n) + 1);
  for (long i = 0; i <= n; ++i) values_[static_cast<std::size_t>(i)] = f(h * static_cast<double>(i));
}

double RadialTable::at(long i) const {
  if (i >= 0) return values_[static_cast<std::size_t>(i)];
  const double v = values_[static_cast<std::size_t>(-i)];
  return parity_ == Parity::even ? v : -v;
}

double RadialTable::operator()(double r) const {
  r = std::abs(r);
  const long last = static_cast<long>(values_.size()) - 1;
  if (r > h_ * static_cast<double>(last)) throw std::out_of_range("RadialTable: radius beyond the table");
  const long i = std::min(last - 2, static_cast<long>(std::floor(r / h_)));
  const double t = r / h_ - static_cast<double>(i);  // in [0, 1] between nodes i and i+1
  // Lagrange weights on nodes i-1, i, i+1, i+2 (t measured from node i).
  const double w0 = -t * (t - 1) * (t - 2) / 6, w1 = (t + 1) * (t - 1) * (t - 2) / 2,
               w2 = -(t + 1) * t * (t - 2) / 2, w3 = (t + 1) * t * (t - 1) / 6;
  return w0 * at(i - 1) + w1 * at(i) + w2 * at(i + 1) + w3 * at(i + 2);
}

}  // namespace cvd::compare
