#include "fem/materials.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "fem/locking.hpp"

namespace cvd::fem {
namespace {

// Voigt index of the symmetric pair (i, j): xx yy zz yz xz xy.
int voigt_index(int i, int j) {
  if (i == j) return i;
  const int s = i + j;  // 1: xy, 2: xz, 3: yz
  return s == 3 ? 3 : s == 2 ? 4 : 5;
}

// The 12 nearest-neighbour directions of the FCC lattice with cubic axes
// along x, y, z: (+-1, +-1, 0)/sqrt 2 and its permutations.
std::array<std::array<double, 3>, 12> fcc_directions() {
  std::array<std::array<double, 3>, 12> n{};
  const double s = 1.0 / std::sqrt(2.0);
  int m = 0;
  for (int zero = 0; zero < 3; ++zero)
    for (int a : {-1, 1})
      for (int b : {-1, 1}) {
        std::array<double, 3> v{};
        const int i = (zero + 1) % 3, j = (zero + 2) % 3;
        v[i] = a * s;
        v[j] = b * s;
        n[m++] = v;
      }
  return n;
}

// Number density of the FCC array with nearest-neighbour distance d.
double fcc_number_density(double d) { return std::sqrt(2.0) / (d * d * d); }

}  // namespace

CubicConstants isotropic_constants(double E, double nu) {
  const double lambda = E * nu / ((1 + nu) * (1 - 2 * nu));
  const double shear = E / (2 * (1 + nu));
  return {lambda + 2 * shear, lambda, shear};
}

CubicConstants lattice_constants(double kn, double kt, double d) {
  const double A = fcc_number_density(d) * d * d / 2;
  return {A * (2 * kn + 2 * kt), A * (kn - kt), A * (kn + kt)};
}

LatticeParameters lattice_parameters(double kn, double kt, double mu, double d) {
  LatticeParameters p{kn, kt, d, kt, ""};
  if (mu > 0) {
    p.kt_reason = "kt = contact.kt: mu > 0, every contact taken as sticking (no sliding contacts, no rattlers)";
  } else {
    p.kt = 0;
    p.kt_reason = "kt = 0: mu = 0, contacts carry no tangential force";
  }
  return p;
}

Tensor4 lattice_tensor_by_sum(double kn, double kt, double d) {
  Tensor4 c{};
  const double A = fcc_number_density(d) * d * d / 2;
  auto delta = [](int a, int b) { return a == b ? 1.0 : 0.0; };
  for (const auto& n : fcc_directions())
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k)
          for (int l = 0; l < 3; ++l) {
            // sym over (ij) and (kl) of delta_ik n_j n_l
            const double sym = 0.25 * (delta(i, k) * n[j] * n[l] + delta(j, k) * n[i] * n[l] +
                                       delta(i, l) * n[j] * n[k] + delta(j, l) * n[i] * n[k]);
            c[i][j][k][l] += A * ((kn - kt) * n[i] * n[j] * n[k] * n[l] + kt * sym);
          }
  return c;
}

double lattice_energy_density(const Matrix3& e, double kn, double kt, double d) {
  double w = 0;
  for (const auto& n : fcc_directions()) {
    std::array<double, 3> du{};  // relative displacement of the neighbour, d eps n
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) du[i] += d * e[i][j] * n[j];
    const double dn = du[0] * n[0] + du[1] * n[1] + du[2] * n[2];
    double dt2 = 0;
    for (int i = 0; i < 3; ++i) dt2 += (du[i] - dn * n[i]) * (du[i] - dn * n[i]);
    w += 0.5 * (kn * dn * dn + kt * dt2);
  }
  return fcc_number_density(d) / 2 * w;
}

Voigt cubic_voigt(const CubicConstants& c) {
  Voigt v{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) v[i][j] = i == j ? c.c11 : c.c12;
  for (int i = 3; i < 6; ++i) v[i][i] = c.c44;
  return v;
}

Tensor4 tensor_from_voigt(const Voigt& v) {
  Tensor4 c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) c[i][j][k][l] = v[voigt_index(i, j)][voigt_index(k, l)];
  return c;
}

Voigt voigt_from_tensor(const Tensor4& c) {
  Voigt v{};
  const int pairs[6][2] = {{0, 0}, {1, 1}, {2, 2}, {1, 2}, {0, 2}, {0, 1}};
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b) v[a][b] = c[pairs[a][0]][pairs[a][1]][pairs[b][0]][pairs[b][1]];
  return v;
}

Tensor4 rotate(const Tensor4& c, const Matrix3& R) {
  Tensor4 out{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) {
          double s = 0;
          for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b)
              for (int p = 0; p < 3; ++p)
                for (int q = 0; q < 3; ++q)
                  s += R[i][a] * R[j][b] * R[k][p] * R[l][q] * c[a][b][p][q];
          out[i][j][k][l] = s;
        }
  return out;
}

Matrix3 rotation_about_z(double t) {
  return {{{std::cos(t), -std::sin(t), 0}, {std::sin(t), std::cos(t), 0}, {0, 0, 1}}};
}

std::array<double, 6> kelvin_eigenvalues(const Voigt& v) {
  // Kelvin form: K_ab = w_a w_b C_ab with w = 1 (normal) or sqrt 2 (shear).
  double a[6][6];
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      a[i][j] = v[i][j] * (i >= 3 ? std::sqrt(2.0) : 1.0) * (j >= 3 ? std::sqrt(2.0) : 1.0);
  // Cyclic Jacobi rotations (Golub & Van Loan, Alg. 8.4.3).
  for (int sweep = 0; sweep < 100; ++sweep) {
    double off = 0, scale = 0;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) (i == j ? scale : off) += a[i][j] * a[i][j];
    if (off <= 1e-30 * scale) break;
    for (int p = 0; p < 5; ++p)
      for (int q = p + 1; q < 6; ++q) {
        if (a[p][q] == 0) continue;
        const double theta = (a[q][q] - a[p][p]) / (2 * a[p][q]);
        const double t = (theta >= 0 ? 1 : -1) / (std::abs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < 6; ++k) {  // A <- A J (columns p, q)
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 6; ++k) {  // A <- J^T A (rows p, q)
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
      }
  }
  std::array<double, 6> ev{};
  for (int i = 0; i < 6; ++i) ev[i] = a[i][i];
  std::sort(ev.begin(), ev.end());
  return ev;
}

void require_positive_definite(const Voigt& v) {
  const auto ev = kelvin_eigenvalues(v);
  double largest = 0;
  for (double e : ev) largest = std::max(largest, std::abs(e));
  if (ev[0] > 1e-12 * largest) return;
  std::ostringstream msg;
  msg << "the stiffness tensor is not positive definite; its eigenvalues (Kelvin form) are";
  for (double e : ev) msg << " " << e;
  throw MaterialError(msg.str());
}

Voigt stiffness_for(const FemConfig& config, const LatticeParameters& lattice,
                    std::vector<std::string>& warnings) {
  CubicConstants c;
  switch (config.material) {
    case Material::isotropic:
      c = isotropic_constants(config.youngs_modulus, config.poisson_ratio);
      if (config.degree == 1 && displacement_near_incompressible(config))
        warnings.push_back("nu = " + std::to_string(config.poisson_ratio) +
                           " is near 0.5: Q1 elements lock (stresses too small); use fem.formulation = \"mixed\"");
      break;
    case Material::cubic: c = {config.c11, config.c12, config.c44}; break;
    case Material::lattice: c = lattice_constants(lattice.kn, lattice.kt, lattice.diameter); break;
  }
  const Voigt v = cubic_voigt(c);
  require_positive_definite(v);
  return v;
}

}  // namespace cvd::fem
