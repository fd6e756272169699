// Stiffness tensors: Voigt/tensor conventions, rotation, the FCC lattice
// constants against a finite-difference energy check, positive definiteness.
#include <gtest/gtest.h>

#include <cmath>

#include "app/fem_box_scene.hpp"
#include "fem/box_problem.hpp"
#include "fem/materials.hpp"

namespace cvd::fem {
namespace {

const double pi = std::acos(-1.0);

TEST(Materials, VoigtTensorRoundTripAndMinorSymmetries) {
  const Voigt v = cubic_voigt({3.0, 1.2, 0.7});
  const Tensor4 c = tensor_from_voigt(v);
  // Voigt index 3 is yz, 4 xz, 5 xy: C44 multiplies the engineering shear.
  EXPECT_EQ(c[1][2][1][2], 0.7);
  EXPECT_EQ(c[2][1][1][2], 0.7);
  EXPECT_EQ(c[0][0][1][1], 1.2);
  EXPECT_EQ(c[0][1][0][0], 0.0);
  const Voigt back = voigt_from_tensor(c);
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b) EXPECT_EQ(back[a][b], v[a][b]);
  // sigma_V = C_V eps_V with gamma = 2 eps: a pure shear eps_xy = e gives sigma_xy = 2 C44 e.
  const double e = 1e-3;
  double sxy = 0;
  for (int k = 0; k < 3; ++k)
    for (int l = 0; l < 3; ++l) {
      const double eps_kl = (k == 0 && l == 1) || (k == 1 && l == 0) ? e : 0.0;
      sxy += c[0][1][k][l] * eps_kl;
    }
  EXPECT_NEAR(sxy, 2 * 0.7 * e, 1e-15);
}

TEST(Materials, RotationBy45DegreesAboutZ) {
  const CubicConstants k{3.0, 1.2, 0.7};
  const Tensor4 r = rotate(tensor_from_voigt(cubic_voigt(k)), rotation_about_z(pi / 4));
  const Voigt v = voigt_from_tensor(r);
  EXPECT_NEAR(v[0][0], (k.c11 + k.c12) / 2 + k.c44, 1e-13);  // C11'
  EXPECT_NEAR(v[0][1], (k.c11 + k.c12) / 2 - k.c44, 1e-13);  // C12'
  EXPECT_NEAR(v[5][5], (k.c11 - k.c12) / 2, 1e-13);          // C66' (xy)
  EXPECT_NEAR(v[3][3], k.c44, 1e-13);                        // C44' (yz) unchanged
  EXPECT_NEAR(v[2][2], k.c11, 1e-13);
}

TEST(Materials, IsotropicCubicIsRotationInvariant) {
  const CubicConstants k = isotropic_constants(2.0, 0.3);
  EXPECT_NEAR(k.c11, k.c12 + 2 * k.c44, 1e-14);
  const Voigt v0 = cubic_voigt(k);
  const Voigt v = voigt_from_tensor(rotate(tensor_from_voigt(v0), rotation_about_z(0.37)));
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b) EXPECT_NEAR(v[a][b], v0[a][b], 1e-13);
  // E and nu back from the constants: G = C44, nu = C12 / (2 (C12 + C44)).
  EXPECT_NEAR(k.c44, 2.0 / (2 * 1.3), 1e-14);
  EXPECT_NEAR(k.c12 / (2 * (k.c12 + k.c44)), 0.3, 1e-14);
}

TEST(Materials, LatticeClosedFormMatchesTheDirectSum) {
  for (const double kt : {0.0, 0.4e5, 1e5}) {
    const double kn = 1e5, d = 1.3;
    const CubicConstants c = lattice_constants(kn, kt, d);
    const Voigt sum = voigt_from_tensor(lattice_tensor_by_sum(kn, kt, d));
    const Voigt closed = cubic_voigt(c);
    for (int a = 0; a < 6; ++a)
      for (int b = 0; b < 6; ++b) EXPECT_NEAR(sum[a][b], closed[a][b], 1e-9 * c.c11) << a << b;
  }
}

// C_ijkl = d^2 W / d eps_ij d eps_kl, by central differences of the bond
// energy of the lattice under a uniform strain (W is quadratic, so the
// second difference is exact up to round-off).
TEST(Materials, LatticeConstantsAgreeWithFiniteDifferenceEnergy) {
  const double kn = 1e5, kt = 3e4, d = 1.0;
  const CubicConstants c = lattice_constants(kn, kt, d);
  const double h = 1e-4;
  auto W = [&](int i, int j, double a, int k, int l, double b) {
    Matrix3 e{};
    e[i][j] += a / 2; e[j][i] += a / 2;  // symmetric perturbations
    e[k][l] += b / 2; e[l][k] += b / 2;
    return lattice_energy_density(e, kn, kt, d);
  };
  auto second = [&](int i, int j, int k, int l) {
    return (W(i, j, h, k, l, h) - W(i, j, h, k, l, -h) - W(i, j, -h, k, l, h) +
            W(i, j, -h, k, l, -h)) / (4 * h * h);
  };
  // eps_xx, eps_xx -> C11; eps_xx, eps_yy -> C12; with eps_xy = eps_yx = a/2
  // the energy is 1/2 C_xyxy (2 (a/2))^2 ... -> d2W/da2 = C44.
  EXPECT_NEAR(second(0, 0, 0, 0), c.c11, 1e-6 * c.c11);
  EXPECT_NEAR(second(0, 0, 1, 1), c.c12, 1e-6 * c.c11);
  EXPECT_NEAR(second(0, 1, 0, 1), c.c44, 1e-6 * c.c11);
  EXPECT_NEAR(second(2, 2, 2, 2), c.c11, 1e-6 * c.c11);
  EXPECT_NEAR(second(1, 2, 1, 2), c.c44, 1e-6 * c.c11);
  EXPECT_NEAR(second(0, 0, 1, 2), 0.0, 1e-6 * c.c11);
  // docs/model.md §7's special cases: kt = kn -> C12 = 0 (nu = 0), kt = 0 -> Cauchy C12 = C44.
  const CubicConstants equal = lattice_constants(kn, kn, d);
  EXPECT_NEAR(equal.c12, 0.0, 1e-9 * equal.c11);
  EXPECT_NEAR(equal.c11, equal.c12 + 2 * equal.c44, 1e-9 * equal.c11);
  const CubicConstants central = lattice_constants(kn, 0, d);
  EXPECT_NEAR(central.c12, central.c44, 1e-9 * central.c11);
}

// The contact state decides the tangential stiffness (docs/fem.md "Lattice
// constants"): the closed form at the carried kt against the direct lattice
// sum, and the Zener ratio 2 (kn + kt) / (kn + 3 kt) of the general formula
// against the ratio of the summed tensor's entries.
TEST(Materials, LatticeConstantsFollowTheContactState) {
  const double kn = 1e5, kt = 8e4, d = 1.0;
  const LatticeParameters frictionless = lattice_parameters(kn, kt, 0.0, d);
  EXPECT_EQ(frictionless.kt, 0.0);
  EXPECT_EQ(frictionless.contact_kt, kt);
  EXPECT_NE(frictionless.kt_reason.find("mu = 0"), std::string::npos) << frictionless.kt_reason;
  const LatticeParameters frictional = lattice_parameters(kn, kt, 0.5, d);
  EXPECT_EQ(frictional.kt, kt);
  EXPECT_NE(frictional.kt_reason.find("sticking"), std::string::npos) << frictional.kt_reason;

  for (const LatticeParameters& p : {frictionless, frictional}) {
    const Voigt sum = voigt_from_tensor(lattice_tensor_by_sum(p.kn, p.kt, p.diameter));
    const CubicConstants c = lattice_constants(p.kn, p.kt, p.diameter);
    const double zener_sum = 2 * sum[3][3] / (sum[0][0] - sum[0][1]);
    EXPECT_NEAR(zener_sum, 2 * (p.kn + p.kt) / (p.kn + 3 * p.kt), 1e-12) << p.kt;
    EXPECT_NEAR(sum[0][0], c.c11, 1e-9 * c.c11);
    EXPECT_NEAR(sum[0][1], c.c12, 1e-9 * c.c11);
    EXPECT_NEAR(sum[3][3], c.c44, 1e-9 * c.c11);
    // The bulk modulus (C11 + 2 C12) / 3 = 2 sqrt2 kn / (3 d) does not depend on kt.
    EXPECT_NEAR((sum[0][0] + 2 * sum[0][1]) / 3, 2 * std::sqrt(2.0) * kn / (3 * d), 1e-9 * c.c11);
  }
  // mu = 0: C11 = sqrt2 kn/d, C12 = C44 = kn/(sqrt2 d), Zener ratio 2 (docs/model.md §7).
  const Voigt central = voigt_from_tensor(lattice_tensor_by_sum(kn, frictionless.kt, d));
  EXPECT_NEAR(central[0][0], std::sqrt(2.0) * kn / d, 1e-9 * kn);
  EXPECT_NEAR(central[0][1], kn / (std::sqrt(2.0) * d), 1e-9 * kn);
  EXPECT_NEAR(central[3][3], kn / (std::sqrt(2.0) * d), 1e-9 * kn);
  EXPECT_NEAR(2 * central[3][3] / (central[0][0] - central[0][1]), 2.0, 1e-12);
}

// fem.material = "lattice" in a frictionless scene solves the kt = 0 solid.
TEST(Materials, LatticeMaterialOfAFrictionlessSceneIsCubicWithZenerTwo) {
  dem::DemConfig dem;
  dem.contact.mu = 0;
  FemConfig f;
  f.material = Material::lattice;
  std::vector<std::string> warnings;
  const ElasticProblem p = box_problem(app::fem_box_scene(dem), f, "", warnings);
  const double kn = dem.contact.kn, d = dem.particle.diameter;
  EXPECT_NEAR(p.stiffness[0][0], std::sqrt(2.0) * kn / d, 1e-9 * kn);
  EXPECT_NEAR(p.stiffness[0][1], kn / (std::sqrt(2.0) * d), 1e-9 * kn);
  EXPECT_NEAR(p.stiffness[3][3], kn / (std::sqrt(2.0) * d), 1e-9 * kn);
  dem.contact.mu = 1;
  const ElasticProblem q = box_problem(app::fem_box_scene(dem), f, "", warnings);
  const CubicConstants c = lattice_constants(kn, dem.contact.kt, d);
  EXPECT_NEAR(q.stiffness[0][0], c.c11, 1e-9 * kn);
  EXPECT_NEAR(q.stiffness[3][3], c.c44, 1e-9 * kn);
}

TEST(Materials, KelvinEigenvaluesOfCubic) {
  const CubicConstants k{3.0, 1.2, 0.7};
  const auto ev = kelvin_eigenvalues(cubic_voigt(k));
  // 2 C44 (x3) = 1.4, C11 - C12 (x2) = 1.8, C11 + 2 C12 = 5.4
  const double expect[6] = {1.4, 1.4, 1.4, 1.8, 1.8, 5.4};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(ev[i], expect[i], 1e-12);
}

TEST(Materials, NotPositiveDefiniteIsRefusedWithEigenvalues) {
  try {
    require_positive_definite(cubic_voigt({1.0, 2.0, 0.5}));  // C11 - C12 < 0
    FAIL() << "accepted an indefinite stiffness";
  } catch (const MaterialError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("not positive definite"), std::string::npos);
    EXPECT_NE(what.find("-1"), std::string::npos) << what;  // the eigenvalue C11 - C12
    EXPECT_NE(what.find("5"), std::string::npos) << what;   // C11 + 2 C12
  }
  EXPECT_NO_THROW(require_positive_definite(cubic_voigt(lattice_constants(1e5, 0, 1))));
}

TEST(Materials, NearIncompressibleQ1Warns) {
  FemConfig f;
  f.poisson_ratio = 0.49;
  f.degree = 1;
  f.formulation = Formulation::displacement;
  std::vector<std::string> warnings;
  stiffness_for(f, {}, warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("lock"), std::string::npos);
  warnings.clear();
  f.degree = 2;
  stiffness_for(f, {}, warnings);
  EXPECT_TRUE(warnings.empty());
  // "auto" solves nu = 0.49 in the mixed formulation, which does not lock.
  f.degree = 1;
  f.formulation = Formulation::automatic;
  stiffness_for(f, {}, warnings);
  EXPECT_TRUE(warnings.empty());
}

}  // namespace
}  // namespace cvd::fem
