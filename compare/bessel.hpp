#pragma once
// Bessel functions J0 and J1 of real argument, for the Hankel integrals
// (compare/quadrature.cpp): glibc's j0/j1 (POSIX). Against mpmath at 40
// digits they are within 2e-16 of the true value up to x = 5000
// (tests/compare/bessel_test.cpp), where std::cyl_bessel_j drifts to 4e-13,
// and they are the faster of the two (bench/compare/RESULTS.md).
#include <math.h>

namespace cvd::compare {

inline double bessel_j0(double x) { return ::j0(x); }
inline double bessel_j1(double x) { return ::j1(x); }

}  // namespace cvd::compare
