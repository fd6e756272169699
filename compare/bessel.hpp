#pragma once
// Bessel functions J0 and J1 of real argument, for the Hankel integrals.
// std::cyl_bessel_j is accurate but slow for large arguments (microseconds);
// these take ~100 ns and agree with it to ~1e-14 (tests/compare/bessel_test.cpp).
namespace cvd::compare {

// |x| <= 25: Miller's backward recurrence J_{k-1} = (2k/x) J_k - J_{k+1},
// normalised by J0 + 2 (J2 + J4 + ...) = 1 (Abramowitz & Stegun 9.1.46, 9.12).
// |x| > 25: Hankel's asymptotic expansion (A&S 9.2.5, 9.2.9, 9.2.10), whose
// smallest term there is below 1e-17.
double bessel_j0(double x);
double bessel_j1(double x);

}  // namespace cvd::compare
