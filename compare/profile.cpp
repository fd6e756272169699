#include "compare/profile.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cvd::compare {

ScalarMap with_values(const ScalarMap& m, std::vector<double> values) {
  if (values.size() != m.size()) throw std::invalid_argument("with_values: size mismatch");
  ScalarMap out{m.x, m.y, std::move(values)};
  return out;
}

ScalarMap sample_radial(const ScalarMap& points, const std::function<double(double)>& f) {
  std::vector<double> v(points.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = f(std::hypot(points.x[i], points.y[i]));
  return with_values(points, std::move(v));
}

Profile circular_profile(const ScalarMap& m, double bin, double r_max) {
  if (!(bin > 0)) throw std::invalid_argument("circular_profile: bin must be positive");
  const std::size_t nbins = static_cast<std::size_t>(std::floor(r_max / bin)) + 1;
  std::vector<double> sum_r(nbins, 0), sum_r2(nbins, 0), sum_v(nbins, 0);
  std::vector<int> n(nbins, 0);
  for (std::size_t i = 0; i < m.size(); ++i) {
    const double r = std::hypot(m.x[i], m.y[i]);
    if (r > r_max) continue;
    const auto k = std::min(nbins - 1, static_cast<std::size_t>(r / bin));
    sum_r[k] += r;
    sum_r2[k] += r * r;
    sum_v[k] += m.value[i];
    ++n[k];
  }
  Profile p;
  for (std::size_t k = 0; k < nbins; ++k)
    if (n[k] > 0) {
      const double mean = sum_r[k] / n[k];
      p.r.push_back(mean);
      p.r_variance.push_back(std::max(0.0, sum_r2[k] / n[k] - mean * mean));
      p.value.push_back(sum_v[k] / n[k]);
      p.count.push_back(n[k]);
    }
  return p;
}

double axis_value(const Profile& p) {
  if (p.size() == 0) throw std::invalid_argument("axis_value: empty profile");
  const std::size_t n = std::min<std::size_t>(5, p.size());
  if (n < 3) return p.value[0];
  Eigen::MatrixXd A(n, 3);
  Eigen::VectorXd b(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double r2 = p.r[k] * p.r[k];
    A(k, 0) = 1;
    A(k, 1) = r2;
    A(k, 2) = r2 * r2;
    b(k) = p.value[k];
  }
  // Scale the columns so that the normal equations stay well conditioned.
  const double s = std::max(1e-300, p.r[n - 1] * p.r[n - 1]);
  A.col(1) /= s;
  A.col(2) /= s * s;
  return A.colPivHouseholderQr().solve(b)(0);
}

namespace {
// Cubic Lagrange interpolation through up to four profile points around [k, k+1].
double interpolate(const Profile& p, std::size_t k, double r) {
  const std::size_t lo = k == 0 ? 0 : k - 1;
  const std::size_t hi = std::min(p.size() - 1, lo + 3);
  double s = 0;
  for (std::size_t i = lo; i <= hi; ++i) {
    double l = 1;
    for (std::size_t j = lo; j <= hi; ++j)
      if (j != i) l *= (r - p.r[j]) / (p.r[i] - p.r[j]);
    s += l * p.value[i];
  }
  return s;
}
}  // namespace

namespace {
// Bin values with the averaging term f''/2 Var(r) removed; f'' by divided
// differences on the (uneven) bin radii, one-sided at the ends.
Profile debiased(const Profile& p) {
  Profile q = p;
  if (p.size() < 3) return q;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const std::size_t i = k == 0 ? 1 : (k + 1 == p.size() ? k - 1 : k);
    const double h1 = p.r[i] - p.r[i - 1], h2 = p.r[i + 1] - p.r[i];
    const double f2 = 2 * ((p.value[i + 1] - p.value[i]) / h2 - (p.value[i] - p.value[i - 1]) / h1) / (h1 + h2);
    q.value[k] = p.value[k] - 0.5 * f2 * p.r_variance[k];
  }
  return q;
}
}  // namespace

double fwhm(const Profile& measured) { return full_width_at(measured, 0.5); }

double full_width_at(const Profile& measured, double fraction) {
  if (measured.size() < 2) return 0;
  const Profile p = debiased(measured);
  std::size_t kmax = 0;
  for (std::size_t k = 1; k < p.size(); ++k)
    if (p.value[k] > p.value[kmax]) kmax = k;
  // The peak of a one-peak profile is its axis value, better than the first bin.
  const double peak = kmax == 0 ? std::max(p.value[0], axis_value(p)) : p.value[kmax];
  const double half = fraction * peak;
  for (std::size_t k = kmax; k + 1 < p.size(); ++k) {
    if (p.value[k] >= half && p.value[k + 1] < half) {
      double a = p.r[k], b = p.r[k + 1];
      for (int it = 0; it < 100; ++it) {  // bisection on the interpolant
        const double m = 0.5 * (a + b);
        (interpolate(p, k, m) >= half ? a : b) = m;
      }
      return a + b;  // 2 * the crossing radius
    }
  }
  return 0;
}

Shape classify_shape(const Profile& p, double dip_threshold) {
  if (p.size() == 0) throw std::invalid_argument("classify_shape: empty profile");
  Shape s;
  std::size_t kmax = 0;
  for (std::size_t k = 1; k < p.size(); ++k)
    if (p.value[k] > p.value[kmax]) kmax = k;
  s.axis = axis_value(p);
  s.peak = std::max(p.value[kmax], kmax == 0 ? s.axis : p.value[kmax]);
  s.peak_radius = kmax == 0 ? 0.0 : p.r[kmax];
  const double dip = s.peak > 0 ? 1.0 - s.axis / s.peak : 0.0;
  if (kmax > 0 && dip > dip_threshold) {
    s.shape = ShapeClass::two_peak;
    s.dip = dip;
  } else {
    s.peak_radius = 0;
    s.peak = std::max(s.axis, p.value[kmax]);
  }
  return s;
}

std::string to_string(ShapeClass s) {
  switch (s) {
    case ShapeClass::one_peak: return "one-peak";
    case ShapeClass::two_peak: return "two-peak";
    case ShapeClass::four_fold: return "four-fold";
  }
  return "?";
}

Misfit misfit(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size() || a.empty()) throw std::invalid_argument("misfit: sizes differ or are empty");
  double d2 = 0, b2 = 0, dmax = 0, bmax = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double d = a[i] - b[i];
    d2 += d * d;
    b2 += b[i] * b[i];
    dmax = std::max(dmax, std::abs(d));
    bmax = std::max(bmax, std::abs(b[i]));
  }
  if (b2 == 0) throw std::invalid_argument("misfit: the reference is zero");
  return {std::sqrt(d2 / b2), dmax / bmax};
}

Misfit misfit(const ScalarMap& a, const ScalarMap& b) {
  if (a.size() != b.size()) throw std::invalid_argument("misfit: the maps have different points");
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::abs(a.x[i] - b.x[i]) > 1e-9 || std::abs(a.y[i] - b.y[i]) > 1e-9)
      throw std::invalid_argument("misfit: the maps have different points");
  return misfit(a.value, b.value);
}

}  // namespace cvd::compare
