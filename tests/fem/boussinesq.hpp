#pragma once
// The Boussinesq point-force solution for the FEM tests, written here from
// docs/model.md §7 (independent of compare/): displacement in closed form, the
// stress from it by Hooke's law with a 4th-order central-difference gradient
// (so that the test of sigma_zz against its own closed form checks the
// displacement formula too).
#include <cmath>

#include "fem/elastic_box.hpp"

namespace cvd::fem::testing {

struct Boussinesq {
  double F = 1;         // downward force [mg]
  double E = 1, nu = 0.25;
  double load_z = 0;    // height of the load point; the solid lies below it

  // u_zeta (into the solid, i.e. -z) and u_x, u_y (docs/model.md §7).
  Vec3 displacement(const Vec3& p) const {
    const double pi = std::acos(-1.0);
    const double x = p[0], y = p[1], zeta = load_z - p[2];
    const double rho = std::sqrt(x * x + y * y + zeta * zeta);
    const double G = E / (2 * (1 + nu));
    const double k = F / (4 * pi * G);
    const double radial = zeta / (rho * rho * rho) - (1 - 2 * nu) / (rho * (rho + zeta));
    const double u_zeta = k * (zeta * zeta / (rho * rho * rho) + 2 * (1 - nu) / rho);
    return {k * x * radial, k * y * radial, -u_zeta};
  }

  // Tension-positive stress tensor sigma[i][j].
  std::array<std::array<double, 3>, 3> stress(const Vec3& p) const {
    double grad[3][3];  // grad[i][j] = d u_i / d x_j
    for (int j = 0; j < 3; ++j) {
      const double h = 1e-3 * std::max(1.0, std::abs(load_z - p[2]));
      auto at = [&](double s) {
        Vec3 q = p;
        q[j] += s;
        return displacement(q);
      };
      const Vec3 a = at(2 * h), b = at(h), c = at(-h), d = at(-2 * h);
      for (int i = 0; i < 3; ++i) grad[i][j] = (-a[i] + 8 * b[i] - 8 * c[i] + d[i]) / (12 * h);
    }
    const double lambda = E * nu / ((1 + nu) * (1 - 2 * nu)), G = E / (2 * (1 + nu));
    const double tr = grad[0][0] + grad[1][1] + grad[2][2];
    std::array<std::array<double, 3>, 3> s{};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) s[i][j] = G * (grad[i][j] + grad[j][i]) + (i == j ? lambda * tr : 0.0);
    return s;
  }

  // docs/model.md §7, compression positive.
  double sigma_zz(const Vec3& p) const {
    const double pi = std::acos(-1.0);
    const double zeta = load_z - p[2];
    const double rho = std::sqrt(p[0] * p[0] + p[1] * p[1] + zeta * zeta);
    return 3 * F * zeta * zeta * zeta / (2 * pi * std::pow(rho, 5));
  }
  double sigma_xx(const Vec3& p) const {
    const double pi = std::acos(-1.0);
    const double x = p[0], y = p[1], zeta = load_z - p[2];
    const double r2 = x * x + y * y, rho = std::sqrt(r2 + zeta * zeta);
    return -(F / (2 * pi)) * ((1 - 2 * nu) / r2 * ((1 - zeta / rho) * (x * x - y * y) / r2 + zeta * y * y / std::pow(rho, 3)) -
                              3 * zeta * x * x / std::pow(rho, 5));
  }
};

}  // namespace cvd::fem::testing
