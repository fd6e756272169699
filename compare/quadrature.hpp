#pragma once
// Quadrature used by the analytic references: Gauss-Legendre rules and the
// Hankel-type integral  I = integral_0^inf f(xi) J_n(xi r) dxi  of a smooth,
// decaying f (docs/model.md §7 layer solution, coarse-grained Boussinesq).
#include <functional>
#include <vector>

namespace cvd::compare {

struct GaussRule {
  std::vector<double> nodes, weights;  // on [-1, 1]
};

// n-point Gauss-Legendre rule (Newton iteration on P_n, Golub-Welsch not needed at these n).
const GaussRule& gauss_legendre(int n);

// integral_a^b f, adaptive: a 12- and a 24-point rule on each piece, halved
// until they agree to max(abs_tol, rel_tol |piece|) (at most max_depth halvings).
double integrate_adaptive(const std::function<double(double)>& f, double a, double b,
                          double abs_tol, double rel_tol = 1e-13, int max_depth = 12);

struct HankelOptions {
  // f decays on this scale in xi (1/depth for exp(-xi depth), 2/w for a
  // Gaussian exp(-xi^2 w^2/4)): panels are never wider than it.
  double xi_scale = 1.0;
  double rel_tol = 1e-12;
  double abs_tol = 1e-300;
  double xi_max = 0;  // hard upper limit; 0 = 2000 xi_scale
};

// integral_0^inf f(xi) J_order(xi r) dxi, order 0 or 1. The range is cut at
// the (approximate) zeros of J_n(xi r), spacing pi/r, so every panel holds at
// most half an oscillation; panels are summed until several consecutive ones
// add less than rel_tol of the running total (f must decay).
double hankel_integral(const std::function<double(double)>& f, int order, double r,
                       const HankelOptions& options);

}  // namespace cvd::compare
