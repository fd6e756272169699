#pragma once
// Adaptive Gauss-Kronrod (7-15) quadrature for the tests: an integrator
// independent of the closed forms it checks.
#include <cmath>
#include <functional>

namespace cvd::cg::test {

inline double gk15(const std::function<double(double)>& f, double a, double b, double& err) {
  static const double xk[8] = {0.991455371120812639, 0.949107912342758525, 0.864864423359769073,
                               0.741531185599394440, 0.586087235467691130, 0.405845151377397167,
                               0.207784955007898468, 0.0};
  static const double wk[8] = {0.022935322010529225, 0.063092092629978553, 0.104790010322250184,
                               0.140653259715525919, 0.169004726639267903, 0.190350578064785410,
                               0.204432940075298892, 0.209482141084727828};
  static const double wg[4] = {0.129484966168869693, 0.279705391489276668, 0.381830050505118945,
                               0.417959183673469388};
  const double c = 0.5 * (a + b), h = 0.5 * (b - a);
  double k = wk[7] * f(c), g = wg[3] * f(c);
  for (int i = 0; i < 7; ++i) {
    const double f1 = f(c - h * xk[i]), f2 = f(c + h * xk[i]);
    k += wk[i] * (f1 + f2);
    if (i % 2 == 1) g += wg[i / 2] * (f1 + f2);
  }
  err = std::abs((k - g) * h);
  return k * h;
}

inline double integrate(const std::function<double(double)>& f, double a, double b, double tol,
                        int depth = 0) {
  double err = 0;
  const double v = gk15(f, a, b, err);
  if (err <= tol || depth > 50) return v;
  const double m = 0.5 * (a + b);
  return integrate(f, a, m, 0.5 * tol, depth + 1) + integrate(f, m, b, 0.5 * tol, depth + 1);
}

}  // namespace cvd::cg::test
