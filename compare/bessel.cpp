#include "compare/bessel.hpp"

#include <cmath>

namespace cvd::compare {
namespace {
constexpr double pi = 3.14159265358979323846;

// J0 and J1 at x > 0 by backward recurrence.
void miller(double x, double& j0, double& j1) {
  if (x < 1e-8) {  // leading series terms
    j0 = 1 - 0.25 * x * x;
    j1 = 0.5 * x;
    return;
  }
  // Start well above x where J_n is negligible; even start index.
  int n = 2 * (static_cast<int>(0.5 * x) + 20);
  double jp1 = 0, j = 1e-300, norm = 0;
  double out0 = 0, out1 = 0;
  for (int k = n; k > 0; --k) {
    const double jm1 = 2.0 * k / x * j - jp1;  // J_{k-1}
    jp1 = j;
    j = jm1;
    if (std::abs(j) > 1e250) {  // rescale: only ratios matter
      j *= 1e-250;
      jp1 *= 1e-250;
      norm *= 1e-250;
      out1 *= 1e-250;
    }
    const int m = k - 1;  // j now holds J_m
    if (m == 1) out1 = j;
    if (m > 0 && m % 2 == 0) norm += 2 * j;
  }
  out0 = j;
  norm += out0;
  j0 = out0 / norm;
  j1 = out1 / norm;
}

// Hankel's expansion for order n (0 or 1) at x > 25.
double asymptotic(int n, double x) {
  const double mu = 4.0 * n * n;
  double p = 1, q = 0, term = 1;
  const double z8 = 8 * x;
  for (int k = 1; k < 40; ++k) {
    const double next = term * (mu - (2.0 * k - 1) * (2.0 * k - 1)) / (k * z8);
    if (std::abs(next) > std::abs(term) && k > 2) break;  // asymptotic: stop at the smallest term
    term = next;
    // terms alternate between Q (odd k) and P (even k), with signs (-1)^{floor(k/2)}
    const double sign = ((k / 2) % 2 == 0) ? 1.0 : -1.0;
    if (k % 2 == 1) q += sign * term;
    else p += sign * term;
    if (std::abs(term) < 1e-17) break;
  }
  const double chi = x - (0.5 * n + 0.25) * pi;
  return std::sqrt(2 / (pi * x)) * (p * std::cos(chi) - q * std::sin(chi));
}
}  // namespace

double bessel_j0(double x) {
  const double a = std::abs(x);
  if (a > 25) return asymptotic(0, a);
  double j0, j1;
  miller(a, j0, j1);
  return j0;
}

double bessel_j1(double x) {
  const double a = std::abs(x);
  double v;
  if (a > 25) {
    v = asymptotic(1, a);
  } else {
    double j0;
    miller(a, j0, v);
  }
  return x < 0 ? -v : v;
}

}  // namespace cvd::compare
