#include "compare/fit.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "compare/radial_table.hpp"

namespace cvd::compare {
namespace {
constexpr double pi = 3.14159265358979323846;

double max_radius(const ScalarMap& m) {
  double r = 0;
  for (std::size_t i = 0; i < m.size(); ++i) r = std::max(r, std::hypot(m.x[i], m.y[i]));
  return r;
}
}  // namespace

Profile model_profile(const ScalarMap& points, double bin, double r_max, const RadialModel& unit_model,
                      double depth) {
  const double reach = std::min(r_max, max_radius(points));
  const RadialTable table([&](double r) { return unit_model(r, depth); }, reach, std::min(0.25 * bin, 0.025));
  return circular_profile(sample_radial(points, [&](double r) { return r <= reach ? table(r) : 0.0; }), bin,
                          r_max);
}

ForceFit fit_force(const Profile& p, const Profile& m) {
  if (p.size() != m.size() || p.size() == 0)
    throw std::invalid_argument("fit_force: the profiles must share their bins");
  double pm = 0, mm = 0, pp = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    pm += p.value[k] * m.value[k];
    mm += m.value[k] * m.value[k];
    pp += p.value[k] * p.value[k];
  }
  if (mm == 0) throw std::invalid_argument("fit_force: the model profile is zero");
  ForceFit f;
  f.force = pm / mm;
  // ||p - F m||^2 = pp - pm^2/mm at the optimum; clamp the rounding.
  f.relative_residual = pp > 0 ? std::sqrt(std::max(0.0, pp - pm * pm / mm) / pp) : 0.0;
  return f;
}

ForceFit fit_force(const ScalarMap& map, double bin, double r_max, const RadialModel& unit_model, double depth) {
  ForceFit f = fit_force(circular_profile(map, bin, r_max), model_profile(map, bin, r_max, unit_model, depth));
  f.depth = depth;
  return f;
}

ForceFit fit_force_free_depth(const ScalarMap& map, double bin, double r_max, const RadialModel& unit_model,
                              double lo, double hi) {
  if (!(lo > 0 && hi > lo)) throw std::invalid_argument("fit_force_free_depth: bad depth range");
  const Profile measured = circular_profile(map, bin, r_max);
  auto residual = [&](double d) { return fit_force(measured, model_profile(map, bin, r_max, unit_model, d)); };
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  double a = lo, b = hi, c = b - g * (b - a), d = a + g * (b - a);
  double fc = residual(c).relative_residual, fd = residual(d).relative_residual;
  while (b - a > 1e-7 * hi) {
    if (fc < fd) {
      b = d, d = c, fd = fc, c = b - g * (b - a), fc = residual(c).relative_residual;
    } else {
      a = c, c = d, fc = fd, d = a + g * (b - a), fd = residual(d).relative_residual;
    }
  }
  const double best = 0.5 * (a + b);
  ForceFit f = residual(best);
  f.depth = best;
  return f;
}

ElasticFit fit_poisson_and_shear(const DisplacementSamples& u, double force, double z_load,
                                 double exclude_radius, bool rigid_offset) {
  const int unknowns = rigid_offset ? 3 : 2;
  std::vector<std::array<double, 3>> rows;
  std::vector<double> rhs;
  const double c = force / (4 * pi);
  std::size_t used = 0;
  for (std::size_t i = 0; i < u.size(); ++i) {
    const double zeta = z_load - u.z[i];
    const double rho = std::sqrt(u.x[i] * u.x[i] + u.y[i] * u.y[i] + zeta * zeta);
    if (rho <= exclude_radius || zeta < 0) continue;
    ++used;
    const double rho3 = rho * rho * rho, g = 1.0 / (rho * (rho + zeta));
    // u_x, u_y: a-coefficient c x zeta/rho^3, b-coefficient -c x g
    rows.push_back({c * u.x[i] * zeta / rho3, -c * u.x[i] * g, 0});
    rhs.push_back(u.ux[i]);
    rows.push_back({c * u.y[i] * zeta / rho3, -c * u.y[i] * g, 0});
    rhs.push_back(u.uy[i]);
    rows.push_back({-c * (zeta * zeta / rho3 + 1 / rho), -c / rho, 1});
    rhs.push_back(u.uz[i]);
  }
  if (used < 3) throw std::runtime_error("fit_poisson_and_shear: fewer than 3 points outside the exclusion radius");
  Eigen::MatrixXd A(static_cast<Eigen::Index>(rows.size()), unknowns);
  Eigen::VectorXd y(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t k = 0; k < rows.size(); ++k) {
    for (int j = 0; j < unknowns; ++j) A(static_cast<Eigen::Index>(k), j) = rows[k][static_cast<std::size_t>(j)];
    y(static_cast<Eigen::Index>(k)) = rhs[k];
  }
  const Eigen::VectorXd sol = A.colPivHouseholderQr().solve(y);
  const double a = sol(0), b = sol(1);
  if (!(a > 0))
    throw std::runtime_error("fit_poisson_and_shear: the fitted 1/G is not positive; the field is not Boussinesq-like");
  ElasticFit f;
  f.shear_modulus = 1 / a;
  f.nu = 0.5 * (1 - b / a);
  f.offset_z = rigid_offset ? sol(2) : 0.0;
  f.relative_residual = y.norm() > 0 ? (A * sol - y).norm() / y.norm() : 0.0;
  f.points = used;
  return f;
}

LinearRegime linear_regime(std::vector<double> applied, std::vector<double> fitted, double tolerance) {
  if (applied.size() != fitted.size()) throw std::invalid_argument("linear_regime: size mismatch");
  std::vector<std::size_t> order(applied.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) { return applied[i] < applied[j]; });
  std::vector<double> ratio;
  for (std::size_t i : order) ratio.push_back(fitted[i] / applied[i]);
  LinearRegime best;
  for (std::size_t i = 0; i < ratio.size(); ++i) {
    double lo = ratio[i], hi = ratio[i];
    for (std::size_t j = i; j < ratio.size(); ++j) {
      lo = std::min(lo, ratio[j]);
      hi = std::max(hi, ratio[j]);
      if (!(lo > 0) || hi > lo * (1 + tolerance)) break;
      const std::size_t n = j - i + 1;
      if (n >= 2 && n > best.count) {  // ties keep the smaller forces
        best.found = true;
        best.count = n;
        best.force_lo = applied[order[i]];
        best.force_hi = applied[order[j]];
        best.mean_ratio = std::accumulate(ratio.begin() + static_cast<long>(i), ratio.begin() + static_cast<long>(j) + 1, 0.0) / static_cast<double>(n);
      }
    }
  }
  return best;
}

}  // namespace cvd::compare
