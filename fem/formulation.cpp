#include "fem/formulation.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace cvd::fem {

double bulk_modulus(const Voigt& c) {
  double s = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s += c[i][j];
  return s / 9;
}

// The trace of C as an operator on symmetric strains (Kelvin form) is
// C11 + C22 + C33 + 2 (C44 + C55 + C66) in Voigt entries; the volumetric
// mode I/sqrt3 takes (1/3) I:C:I = 3K of it, the five deviatoric modes the
// rest, 2G each on average.
double mean_shear_modulus(const Voigt& c) {
  const double trace = c[0][0] + c[1][1] + c[2][2] + 2 * (c[3][3] + c[4][4] + c[5][5]);
  return (trace - 3 * bulk_modulus(c)) / 10;
}

Voigt deviatoric_stiffness(const Voigt& c) {
  const double K = bulk_modulus(c);
  double scale = 0;
  for (const auto& row : c)
    for (double v : row) scale = std::max(scale, std::abs(v));
  // C : I in Voigt form is the row sums over the normal columns.
  for (int a = 0; a < 6; ++a) {
    const double row = c[a][0] + c[a][1] + c[a][2];
    const double want = a < 3 ? 3 * K : 0.0;
    if (std::abs(row - want) > 1e-12 * scale) {
      std::ostringstream msg;
      msg << "the mixed formulation needs C : I = 3K I (isotropic or cubic); row " << a
          << " of the Voigt stiffness gives " << row << " instead of " << want;
      throw MaterialError(msg.str());
    }
  }
  Voigt d = c;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) d[i][j] -= K;
  return d;
}

double isotropic_bulk_to_shear(double nu) { return 2 * (1 + nu) / (3 * (1 - 2 * nu)); }

Formulation resolved_formulation(Formulation requested, const Voigt& c) {
  if (requested != Formulation::automatic) return requested;
  const double ratio = bulk_modulus(c) / mean_shear_modulus(c);
  // Strictly above, with a margin for round-off: nu = 0.3 itself stays displacement.
  return ratio > isotropic_bulk_to_shear(mixed_above_poisson_ratio) * (1 + 1e-9) ? Formulation::mixed
                                                                                : Formulation::displacement;
}

Formulation solved_formulation(const FemConfig& config, const LatticeParameters& lattice) {
  std::vector<std::string> warnings;
  return resolved_formulation(config.formulation, stiffness_for(config, lattice, warnings));
}

std::string formulation_name(Formulation f) {
  return f == Formulation::mixed ? "mixed" : f == Formulation::displacement ? "displacement" : "auto";
}

}  // namespace cvd::fem
