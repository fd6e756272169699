#include "compare/constants_fit.hpp"

#include <Eigen/Dense>
#include <boost/math/tools/minima.hpp>
#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

namespace cvd::compare {

ScaledMisfit scaled_misfit(const FitTarget& t, const FitResponse& r) {
  if (r.base.size() != t.base.size() || r.displacement.size() != t.displacement.size() || t.base.empty())
    throw std::invalid_argument("scaled_misfit: the response and the target have different points");
  double d2 = 0, b2 = 0;
  for (std::size_t i = 0; i < t.base.size(); ++i) {
    d2 += (r.base[i] - t.base[i]) * (r.base[i] - t.base[i]);
    b2 += t.base[i] * t.base[i];
  }
  if (!(b2 > 0)) throw std::invalid_argument("scaled_misfit: the target base map is zero");
  ScaledMisfit m;
  m.base = std::sqrt(d2 / b2);
  if (t.displacement.empty()) {
    m.misfit = m.base;
    return m;
  }
  double uu = 0, ut = 0, tt = 0;
  for (std::size_t i = 0; i < t.displacement.size(); ++i) {
    uu += r.displacement[i] * r.displacement[i];
    ut += r.displacement[i] * t.displacement[i];
    tt += t.displacement[i] * t.displacement[i];
  }
  if (!(uu > 0 && tt > 0)) throw std::invalid_argument("scaled_misfit: a displacement field is zero");
  const double s = ut / uu;  // u = s u_1 best, i.e. the solid is 1/s times as stiff as the unit one
  m.displacement = std::sqrt(std::max(0.0, tt - s * ut) / tt);
  m.scale = s > 0 ? 1 / s : 0;
  m.misfit = std::sqrt(0.5 * (m.base * m.base + m.displacement * m.displacement));
  return m;
}

OneRatioFit fit_one_ratio(const OneRatioResponse& solve, const FitTarget& target, double lo, double hi,
                          int scan_points, double tolerance) {
  if (!(hi > lo) || scan_points < 3) throw std::invalid_argument("fit_one_ratio: need lo < hi and 3 scan points");
  std::map<double, ScaledMisfit> seen;
  auto misfit_at = [&](double x) {
    if (auto it = seen.find(x); it != seen.end()) return it->second.misfit;
    const ScaledMisfit m = scaled_misfit(target, solve(x));
    seen[x] = m;
    return m.misfit;
  };
  std::vector<double> scan(static_cast<std::size_t>(scan_points));
  for (int k = 0; k < scan_points; ++k) scan[static_cast<std::size_t>(k)] = lo + (hi - lo) * k / (scan_points - 1);
  std::size_t kbest = 0;
  for (std::size_t k = 0; k < scan.size(); ++k)
    if (misfit_at(scan[k]) < misfit_at(scan[kbest])) kbest = k;
  const double a = scan[kbest == 0 ? 0 : kbest - 1], b = scan[std::min(scan.size() - 1, kbest + 1)];
  // Brent on misfit^2, which is smooth at its minimum (the misfit itself has
  // a kink where it reaches zero, which defeats the parabolic steps). Boost's
  // tolerance is relative to |x|: 2^(1 - bits) |x| <= tolerance.
  const double x_scale = std::max({std::abs(a), std::abs(b), tolerance});
  const int bits = std::clamp(static_cast<int>(std::ceil(1 - std::log2(tolerance / x_scale))), 4, 40);
  std::uintmax_t max_iter = 60;
  boost::math::tools::brent_find_minima(
      [&](double x) {
        const double m = misfit_at(x);
        return m * m;
      },
      a, b, bits, max_iter);

  OneRatioFit f;
  for (const auto& [x, m] : seen) f.solves.emplace_back(x, m);
  std::size_t ib = 0;
  for (std::size_t i = 1; i < f.solves.size(); ++i)
    if (f.solves[i].second.misfit < f.solves[ib].second.misfit) ib = i;
  f.best = f.solves[ib].first;
  f.at_best = f.solves[ib].second;
  // The range within +10 %: walk out from the best, interpolating linearly at the crossing.
  const double level = 1.1 * f.at_best.misfit;
  f.within_10_percent_lo = f.solves.front().first;
  for (std::size_t i = ib; i > 0; --i)
    if (f.solves[i - 1].second.misfit > level) {
      const auto& [x0, m0] = f.solves[i - 1];
      const auto& [x1, m1] = f.solves[i];
      f.within_10_percent_lo = x0 + (level - m0.misfit) / (m1.misfit - m0.misfit) * (x1 - x0);
      break;
    }
  f.within_10_percent_hi = f.solves.back().first;
  for (std::size_t i = ib; i + 1 < f.solves.size(); ++i)
    if (f.solves[i + 1].second.misfit > level) {
      const auto& [x0, m0] = f.solves[i];
      const auto& [x1, m1] = f.solves[i + 1];
      f.within_10_percent_hi = x0 + (level - m0.misfit) / (m1.misfit - m0.misfit) * (x1 - x0);
      break;
    }
  // Curvature of misfit^2 (smooth where the misfit itself has a kink at a
  // zero minimum): the parabola through the best and its neighbours among the solves.
  if (f.solves.size() >= 3) {
    const std::size_t i = std::clamp<std::size_t>(ib, 1, f.solves.size() - 2);
    const double x0 = f.solves[i - 1].first, x1 = f.solves[i].first, x2 = f.solves[i + 1].first;
    auto sq = [&](std::size_t k) { return f.solves[k].second.misfit * f.solves[k].second.misfit; };
    const double y0 = sq(i - 1), y1 = sq(i), y2 = sq(i + 1);
    f.curvature = 2 * ((y2 - y1) / (x2 - x1) - (y1 - y0) / (x1 - x0)) / (x2 - x0);
  }
  return f;
}

namespace {

// The residual whose squared norm is misfit^2 (scaled_misfit):
// r = [(b - b_DEM) / ||b_DEM||, (s u_1 - u_DEM) / ||u_DEM||] / sqrt 2
// (the base part alone without displacements), s the closed-form scale.
Eigen::VectorXd residual(const FitTarget& t, const FitResponse& r) {
  const bool with_u = !t.displacement.empty();
  const std::size_t nb = t.base.size(), nu = t.displacement.size();
  Eigen::VectorXd v(static_cast<Eigen::Index>(nb + nu));
  double b2 = 0, uu = 0, ut = 0, tt = 0;
  for (double x : t.base) b2 += x * x;
  for (std::size_t i = 0; i < nu; ++i) {
    uu += r.displacement[i] * r.displacement[i];
    ut += r.displacement[i] * t.displacement[i];
    tt += t.displacement[i] * t.displacement[i];
  }
  const double w = with_u ? std::sqrt(0.5) : 1.0, s = uu > 0 ? ut / uu : 0;
  for (std::size_t i = 0; i < nb; ++i) v(static_cast<Eigen::Index>(i)) = w * (r.base[i] - t.base[i]) / std::sqrt(b2);
  for (std::size_t i = 0; i < nu; ++i)
    v(static_cast<Eigen::Index>(nb + i)) = w * (s * r.displacement[i] - t.displacement[i]) / std::sqrt(tt);
  return v;
}

// Eigen's functor protocol for LevenbergMarquardt / NumericalDiff, for any
// number of ratios. With `seen` set, every solve is recorded (ratios and
// misfit) and no point is solved twice. A budget
// (max_solves >= 0) makes a call that would pass it return -1, which stops
// Levenberg-Marquardt (status UserAsked); df, its own forward differences
// (NumericalDiff's steps), refuses a Jacobian the budget cannot pay whole.
struct RatioResidual {
  using Scalar = double;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;
  std::function<FitResponse(const Eigen::VectorXd&)> solve;
  std::function<bool(const Eigen::VectorXd&)> admissible;
  const FitTarget* target = nullptr;
  Eigen::Index inputs_ = 0, values_ = 0;
  int* solves = nullptr;
  std::vector<std::pair<Eigen::VectorXd, ScaledMisfit>>* seen = nullptr;  // the points solved
  int max_solves = -1;
  double epsfcn = 1e-8;
  int inputs() const { return static_cast<int>(inputs_); }
  int values() const { return static_cast<int>(values_); }
  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& f) const {
    if (!admissible(x)) {
      f = Eigen::VectorXd::Constant(values_, 1.0);  // misfit^2 = n: far worse than any solid
      return 0;
    }
    // A point solved already (Levenberg-Marquardt's first residual is the
    // check's own solve; df starts from the point just accepted) is not
    // solved again.
    for (const auto& [xs, fs] : cache_)
      if (xs == x) {
        f = fs;
        return 0;
      }
    if (max_solves >= 0 && *solves >= max_solves) return -1;
    ++*solves;
    const FitResponse r = solve(x);
    f = residual(*target, r);
    if (seen) {
      seen->emplace_back(x, scaled_misfit(*target, r));
      cache_.emplace_back(x, f);
    }
    return 0;
  }
  int df(const Eigen::VectorXd& x, Eigen::MatrixXd& jac) const {
    if (max_solves >= 0 && *solves + inputs_ + 1 > max_solves) return -1;  // the step after it too
    Eigen::VectorXd f0, f1;
    if ((*this)(x, f0) < 0) return -1;
    jac.resize(values_, inputs_);
    const double eps = std::sqrt(std::max(epsfcn, std::numeric_limits<double>::epsilon()));
    for (Eigen::Index j = 0; j < inputs_; ++j) {
      Eigen::VectorXd xj = x;
      const double h = x(j) != 0 ? eps * std::abs(x(j)) : eps;
      xj(j) += h;
      if ((*this)(xj, f1) < 0) return -1;
      jac.col(j) = (f1 - f0) / h;
    }
    return 0;
  }
  mutable std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> cache_;  // with seen: residuals solved
};

}  // namespace

TwoRatioFit fit_two_ratios(const TwoRatioResponse& solve, const FitTarget& target,
                           const std::function<bool(const std::array<double, 2>&)>& admissible,
                           std::array<double, 2> lo, std::array<double, 2> hi, int scan_points) {
  if (scan_points < 2) throw std::invalid_argument("fit_two_ratios: need 2 scan points per ratio");
  TwoRatioFit fit;
  RatioResidual functor;
  functor.solve = [&](const Eigen::VectorXd& x) { return solve({x(0), x(1)}); };
  functor.admissible = [&](const Eigen::VectorXd& x) { return admissible({x(0), x(1)}); };
  functor.target = &target;
  functor.inputs_ = 2;
  functor.values_ = static_cast<Eigen::Index>(target.base.size() + target.displacement.size());
  functor.solves = &fit.solves;
  // The coarse scan.
  Eigen::VectorXd x(2), f;
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < scan_points; ++i)
    for (int j = 0; j < scan_points; ++j) {
      const std::array<double, 2> q{lo[0] + (hi[0] - lo[0]) * i / (scan_points - 1),
                                    lo[1] + (hi[1] - lo[1]) * j / (scan_points - 1)};
      if (!admissible(q)) continue;
      Eigen::VectorXd xi(2);
      xi << q[0], q[1];
      functor(xi, f);
      if (f.squaredNorm() < best) best = f.squaredNorm(), x = xi;
    }
  if (!std::isfinite(best)) throw std::invalid_argument("fit_two_ratios: no admissible point in the scan");
  // Levenberg-Marquardt from the scan's best; forward differences of 1e-4 x
  // (epsfcn = 1e-8): well above the FEM's solver tolerance. Stopped at 1e-3
  // relative in the ratios (xtol) or 1e-6 relative in misfit^2 (ftol), the
  // one-ratio fit's tolerance: far below the flatness (+10 % ranges of a few
  // 1e-2 on the boxes measured), while 1e-6 / 1e-10 took 72 solves on the
  // 40 d box (bench/fem/RESULTS.md).
  Eigen::NumericalDiff<RatioResidual> diff(functor, 1e-8);
  Eigen::LevenbergMarquardt<Eigen::NumericalDiff<RatioResidual>> lm(diff);
  lm.parameters.xtol = 1e-3;
  lm.parameters.ftol = 1e-6;
  lm.parameters.maxfev = 200;
  fit.optimiser_status = static_cast<int>(lm.minimize(x));
  fit.best = {x(0), x(1)};
  fit.at_best = scaled_misfit(target, solve(fit.best));
  ++fit.solves;
  // Gauss-Newton curvature of misfit^2 = |r|^2: H = 2 J^T J, J by forward differences.
  Eigen::MatrixXd J(functor.values_, 2);
  Eigen::VectorXd f0, f1;
  functor(x, f0);
  for (int k = 0; k < 2; ++k) {
    Eigen::VectorXd xk = x;
    double h = 1e-4 * std::max(std::abs(x(k)), 1e-2);
    xk(k) += h;
    // At the admissible region's edge, the backward difference (the region's
    // outside has no solid to differentiate).
    if (!admissible({xk(0), xk(1)})) h = -h, xk(k) = x(k) + h;
    functor(xk, f1);
    J.col(k) = (f1 - f0) / h;
  }
  const Eigen::Matrix2d H = 2 * J.transpose() * J;
  const double m2 = fit.at_best.misfit * fit.at_best.misfit;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) fit.curvature[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = H(i, j);
    // misfit^2 + H_ii d^2 / 2 = 1.21 misfit^2
    fit.within_10_percent_half_range[static_cast<std::size_t>(i)] = H(i, i) > 0 ? std::sqrt(0.42 * m2 / H(i, i)) : INFINITY;
  }
  return fit;
}

DiscretisationCheck check_discretisation(const RatiosResponse& solve, const FitTarget& target,
                                         const std::vector<double>& fitted, const ScaledMisfit& in_fit,
                                         const std::vector<std::array<double, 2>>& ratio_ranges,
                                         const std::function<bool(const std::vector<double>&)>& admissible,
                                         int polish_solves) {
  if (fitted.empty() || ratio_ranges.size() != fitted.size())
    throw std::invalid_argument("check_discretisation: one range per fitted ratio");
  DiscretisationCheck c;
  c.fitted = fitted;
  c.in_fit = in_fit;
  c.ratio_ranges = ratio_ranges;
  c.misfit_allowance = 0.1 * in_fit.misfit;
  auto to_vector = [](const Eigen::VectorXd& x) { return std::vector<double>(x.data(), x.data() + x.size()); };
  std::vector<std::pair<Eigen::VectorXd, ScaledMisfit>> seen;
  RatioResidual functor;
  functor.solve = [&](const Eigen::VectorXd& x) { return solve(to_vector(x)); };
  functor.admissible = [&](const Eigen::VectorXd& x) { return admissible(to_vector(x)); };
  functor.target = &target;
  functor.inputs_ = static_cast<Eigen::Index>(fitted.size());
  functor.values_ = static_cast<Eigen::Index>(target.base.size() + target.displacement.size());
  functor.solves = &c.solves;
  functor.seen = &seen;
  Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(fitted.data(), functor.inputs_);
  // The check: the fit's best as it is (the polish's first residual, the same point, reuses it).
  Eigen::VectorXd f;
  functor(x, f);
  c.checked = seen.front().second;
  c.polished = fitted;
  c.at_polished = c.checked;
  if (polish_solves > 1) {
    // Levenberg-Marquardt from the fit's best, with the same stopping rules
    // as fit_two_ratios; the budget counts the check's solve. Its first
    // residual is the check's point, not solved again.
    functor.max_solves = polish_solves;
    Eigen::LevenbergMarquardt<RatioResidual> lm(functor);
    lm.parameters.xtol = 1e-3;
    lm.parameters.ftol = 1e-6;
    lm.parameters.maxfev = polish_solves;
    c.optimiser_status = static_cast<int>(lm.minimize(x));
    // The best point solved (a stop on the budget leaves x where LM stood).
    std::size_t ib = 0;
    for (std::size_t i = 1; i < seen.size(); ++i)
      if (seen[i].second.misfit < seen[ib].second.misfit) ib = i;
    c.polished = to_vector(seen[ib].first);
    c.at_polished = seen[ib].second;
  }
  bool outside = false;
  for (std::size_t i = 0; i < fitted.size(); ++i)
    outside = outside || c.polished[i] < ratio_ranges[i][0] || c.polished[i] > ratio_ranges[i][1];
  c.discretisation_limited = std::abs(c.checked.misfit - c.in_fit.misfit) > c.misfit_allowance || outside;
  return c;
}

}  // namespace cvd::compare
