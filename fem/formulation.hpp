#pragma once
// The volumetric-deviatoric split of the stiffness behind the mixed
// displacement-pressure formulation (docs/fem.md, "Mixed formulation"), and
// the choice between the two formulations. Plain arrays, no deal.II.
//
// For a stiffness that maps the identity onto a multiple of itself,
// C : I = 3K I (isotropic and cubic solids in any orientation), the split
//   C = C_dev + K I (x) I,   K = (C11 + 2 C12) / 3 for cubic axes,
// is exact: C_dev : I = 0 and C_dev maps deviatoric strains to deviatoric
// stresses. With the pressure p = -K div u as its own field,
//   sigma = C_dev : eps(u) - p I,
// the stiffness that multiplies the volumetric strain, K, appears only as 1/K
// in the pressure equation, and nothing locks as K/G grows.
#include <string>

#include "fem/config.hpp"
#include "fem/materials.hpp"

namespace cvd::fem {

// Bulk modulus K = (1/9) I : C : I (the Voigt bulk modulus; exact for cubic).
double bulk_modulus(const Voigt& c);

// Shear modulus G as the mean of C's eigenvalues on the five deviatoric
// strain modes, each eigenvalue being 2G: G = (1/10) (C : P_dev) :: P_dev,
// i.e. the Voigt average (C11 - C12 + 3 C44) / 5 for cubic axes; mu for an
// isotropic solid.
double mean_shear_modulus(const Voigt& c);

// C_dev = C - K I (x) I. Throws MaterialError when C : I is not a multiple
// of I (then the split would couple p to deviatoric strain).
Voigt deviatoric_stiffness(const Voigt& c);

// K/G of an isotropic solid with Poisson ratio nu: 2(1+nu) / (3(1-2nu)).
double isotropic_bulk_to_shear(double nu);

// Where "auto" changes formulation: the K/G of isotropic nu = 0.3 (2.17).
constexpr double mixed_above_poisson_ratio = 0.3;

// The formulation to solve: the one asked for, or for automatic the mixed
// one when K/G of the stiffness is above isotropic_bulk_to_shear(0.3).
Formulation resolved_formulation(Formulation requested, const Voigt& c);

// The formulation a config is solved in: resolved_formulation of its
// stiffness (stiffness_for, with `lattice` for the lattice material; its
// warnings are the stage's to give). Throws MaterialError as stiffness_for.
Formulation solved_formulation(const FemConfig& config, const LatticeParameters& lattice);

std::string formulation_name(Formulation f);

}  // namespace cvd::fem
