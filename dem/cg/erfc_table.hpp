#pragma once
// erfc(u) for u >= 0 at the cost of one polynomial: Taylor polynomials of
// degree 8 about the centres of cells 1/64 wide on [0, 4.5), built once
// from the exact derivatives
//   erfc^(n)(x) = (2/sqrt pi) (-1)^n H_{n-1}(x) exp(-x^2)   (H: Hermite, physicists'),
// relative error below 1e-16 + rounding (the remainder term is
// 2x H_8(x) t^9 / 9!, |t| <= 1/128: at most 5e-17 at x = 4.5); std::erfc
// beyond. Checked against std::erfc in tests/cg/kernel_test.cpp.
#include <algorithm>
#include <array>
#include <cmath>

namespace cvd::cg {

class ErfcTable {
 public:
  static constexpr int cells_per_unit = 64;
  static constexpr double u_max = 4.5;
  static constexpr int degree = 8;
  static constexpr int cells = static_cast<int>(u_max * cells_per_unit);

  ErfcTable() {
    constexpr double two_over_sqrt_pi = 1.12837916709551257390;
    for (int c = 0; c < cells; ++c) {
      const double x = (c + 0.5) / cells_per_unit;
      const double g = two_over_sqrt_pi * std::exp(-x * x);
      std::array<double, degree + 1> h{};  // H_0 .. H_degree at x
      h[0] = 1;
      h[1] = 2 * x;
      for (int n = 1; n < degree; ++n) h[n + 1] = 2 * x * h[n] - 2 * n * h[n - 1];
      double* k = coef_.data() + c * (degree + 1);
      k[0] = std::erfc(x);
      double factorial = 1;
      for (int n = 1; n <= degree; ++n) {
        factorial *= n;
        k[n] = ((n % 2) ? -1.0 : 1.0) * g * h[n - 1] / factorial;
      }
      for (int n = 0; n <= degree; ++n) rows_[row_width * c + n] = k[n];
    }
  }

  // erfc(u), u >= 0.
  double operator()(double u) const {
    if (!(u < u_max)) return std::erfc(u);
    return in_range(u);
  }

  // erfc(u) for 0 <= u < u_max, branch-free (a vectorising loop's form);
  // u beyond the table is clamped to its last cell: the caller must take
  // such points elsewhere (kernel.hpp's row form does).
  double in_range(double u) const {
    const int c = std::min(static_cast<int>(u * cells_per_unit), cells - 1);
    const double t = u - (c + 0.5) * (1.0 / cells_per_unit);
    const double* k = coef_.data() + c * (degree + 1);
    // Estrin's scheme: shorter dependency chains than Horner.
    const double t2 = t * t, t4 = t2 * t2;
    const double p01 = k[0] + k[1] * t, p23 = k[2] + k[3] * t, p45 = k[4] + k[5] * t, p67 = k[6] + k[7] * t;
    return (p01 + p23 * t2) + (p45 + p67 * t2) * t4 + k[8] * (t4 * t4);
  }

  // The coefficients, degree + 1 per cell, for loops that inline the lookup.
  const double* coefficients() const { return coef_.data(); }
  // The same, each cell's row padded to a multiple of four doubles and
  // 32-byte aligned, so that four vector lanes' rows load whole and
  // transpose in registers (AVX2 has no 16-entry permute for ErfcWide, and
  // its gathers cost more than the transpose).
  static constexpr int row_width = 12;
  const double* cell_rows() const { return rows_.data(); }

 private:
  std::array<double, cells*(degree + 1)> coef_{};
  alignas(32) std::array<double, row_width * cells> rows_{};
};

// The one table (built at first use; thread-safe static initialisation).
inline const ErfcTable& erfc_table() {
  static const ErfcTable table;
  return table;
}

// erfc(u) on [0, 3.5) from 16 cells only, so that a vector loop can pick a
// cell's coefficients with an in-register permute (16 entries) instead of
// a gather: Taylor polynomials of degree 17 about the cell centres (cells
// 7/32 wide), from the same Hermite derivatives as ErfcTable. Remainder
// relative to erfc about (2 u h/2)^18 / 18! <= 1.3e-18 (u = 3.5, h = 7/32);
// checked against std::erfc in tests/cg/kernel_test.cpp. Coefficient n of
// cell c is at coefficients()[16 n + c].
class ErfcWide {
 public:
  static constexpr int cells = 16;
  static constexpr double u_max = 3.5;
  static constexpr double width = u_max / cells;
  static constexpr int degree = 17;

  ErfcWide() {
    constexpr double two_over_sqrt_pi = 1.12837916709551257390;
    for (int c = 0; c < cells; ++c) {
      const double x = (c + 0.5) * width;
      const double g = two_over_sqrt_pi * std::exp(-x * x);
      std::array<double, degree + 1> h{};
      h[0] = 1;
      h[1] = 2 * x;
      for (int n = 1; n < degree; ++n) h[n + 1] = 2 * x * h[n] - 2 * n * h[n - 1];
      coef_[c] = std::erfc(x);
      double factorial = 1;
      for (int n = 1; n <= degree; ++n) {
        factorial *= n;
        coef_[16 * n + c] = ((n % 2) ? -1.0 : 1.0) * g * h[n - 1] / factorial;
      }
    }
  }

  // erfc(u), 0 <= u < u_max (the scalar form of the vector loop's).
  double operator()(double u) const {
    const int c = std::min(static_cast<int>(u * (1.0 / width)), cells - 1);
    const double t = u - (c + 0.5) * width;
    double p = coef_[16 * degree + c];
    for (int n = degree - 1; n >= 0; --n) p = p * t + coef_[16 * n + c];
    return p;
  }

  const double* coefficients() const { return coef_.data(); }

 private:
  std::array<double, 16 * (degree + 1)> coef_{};
};

inline const ErfcWide& erfc_wide() {
  static const ErfcWide table;
  return table;
}

}  // namespace cvd::cg
