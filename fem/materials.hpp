#pragma once
// Elastic stiffness of the FEM box (docs/model.md §7): isotropic, cubic along
// the box axes, and the affine (Born) constants of the FCC contact network.
// Plain arrays, no deal.II, so that the physics is testable on its own.
//
// Conventions: tension-positive mechanics (sigma = C : eps). Voigt order
// xx, yy, zz, yz, xz, xy with engineering shear strains (gamma = 2 eps), so
// that sigma_V = C_V eps_V and C_V(3,3) = C44 = C_yzyz.
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "fem/config.hpp"

namespace cvd::fem {

using Voigt = std::array<std::array<double, 6>, 6>;
// Full fourth-order tensor C[i][j][k][l], i.e. 81 numbers.
using Tensor4 = std::array<std::array<std::array<std::array<double, 3>, 3>, 3>, 3>;
using Matrix3 = std::array<std::array<double, 3>, 3>;

// The cubic constants along the box axes; isotropy is C11 = C12 + 2 C44.
struct CubicConstants {
  double c11 = 0, c12 = 0, c44 = 0;
};

// Isotropic: lambda = E nu / ((1+nu)(1-2nu)), G = E / (2(1+nu));
// C11 = lambda + 2G, C12 = lambda, C44 = G.
CubicConstants isotropic_constants(double youngs_modulus, double poisson_ratio);

// Affine FCC constants (docs/model.md §7, derived in docs/fem.md "Lattice
// constants"):
//   C_ijkl = (n_p d^2 / 2) sum_n [(k_n - k_t) n_i n_j n_k n_l + k_t sym(delta_ik n_j n_l)],
//   n_p = sqrt(2)/d^3, 12 directions n = (+-1, +-1, 0)/sqrt(2) and permutations.
// Lattice sums over those directions: sum n_x^4 = 2, sum n_x^2 n_y^2 = 1,
// sum n_x^2 = 4, so with A = n_p d^2 / 2 = sqrt(2) / (2 d):
//   C11 = A (2 k_n + 2 k_t),  C12 = A (k_n - k_t),  C44 = A (k_n + k_t),
//   Zener ratio 2 C44 / (C11 - C12) = 2 (k_n + k_t) / (k_n + 3 k_t).
// k_t = 0 (frictionless contacts) gives the Cauchy relation C12 = C44 and
// Zener ratio 2; k_t = k_n gives C12 = 0 and C11 = C12 + 2 C44 (isotropic, nu = 0).
CubicConstants lattice_constants(double kn, double kt, double diameter);

// The same constants by the direct lattice sum of the formula above (the
// 81-component tensor), for cross-checks.
Tensor4 lattice_tensor_by_sum(double kn, double kt, double diameter);

// Strain energy density of the affine FCC network under a uniform strain:
// W = (n_p / 2) sum over the 12 neighbours of (1/2) [k_n dn^2 + k_t |dt|^2],
// with the relative displacement d eps n split into normal dn = d n.eps.n and
// tangential dt (each bond shared by two particles, hence n_p/2).
double lattice_energy_density(const Matrix3& strain, double kn, double kt, double diameter);

Voigt cubic_voigt(const CubicConstants& c);
Tensor4 tensor_from_voigt(const Voigt& v);
Voigt voigt_from_tensor(const Tensor4& c);

// C'_ijkl = R_ia R_jb R_kc R_ld C_abcd.
Tensor4 rotate(const Tensor4& c, const Matrix3& rotation);
Matrix3 rotation_about_z(double angle);

// Eigenvalues (ascending) of the stiffness as a symmetric operator on
// symmetric strains: the Kelvin (Mandel) 6x6 form, shear rows scaled by
// sqrt 2, so that its eigenvalues are those of the tensor.
std::array<double, 6> kelvin_eigenvalues(const Voigt& v);

// The stiffness a scene asks for, checked. Throws MaterialError when it is
// not positive definite (the message lists the eigenvalues); warnings
// (nu near 0.5: Q1 locks) go to `warnings`.
class MaterialError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
// The contact network the affine constants stand for. kt is the tangential
// stiffness the contacts carry (what lattice_constants uses), contact_kt the
// contact law's k_t, kt_reason why they differ or not.
struct LatticeParameters {
  double kn = 1e5, kt = 1e5, diameter = 1;
  double contact_kt = 1e5;
  std::string kt_reason;
};
// The network of a DEM contact law (docs/fem.md "Lattice constants"): a
// contact with mu = 0 carries no tangential force, so kt = 0 there; with
// mu > 0 every contact is taken to stick (kt = the law's k_t) and every
// site to have its 12 neighbours in contact (no rattlers, no open or sliding
// contacts): the affine limit of the settled lattice.
LatticeParameters lattice_parameters(double kn, double kt, double mu, double diameter);
Voigt stiffness_for(const FemConfig& config, const LatticeParameters& lattice,
                    std::vector<std::string>& warnings);
void require_positive_definite(const Voigt& v);

}  // namespace cvd::fem
