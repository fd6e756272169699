#pragma once
// Fits of the continuum references to measured fields (docs/model.md §8): the
// Boussinesq force F_B of a stress map, the effective Poisson ratio and shear
// modulus of a displacement field, and the linear regime of a force sweep.
#include <functional>
#include <vector>

#include "compare/profile.hpp"

namespace cvd::compare {

// A reference sigma_zz for unit force: value at radius r on the plane at
// the given depth below the load point (point Boussinesq, its coarse-grained
// version, the layer ...). Linear in the force.
using RadialModel = std::function<double(double r, double depth)>;

// The model evaluated on the map's own points and profiled with the same
// bins, so that a profile is always set beside the profile of its reference
// on the same points (like with like). Tabulated at spacing min(bin/4, 0.025).
Profile model_profile(const ScalarMap& points, double bin, double r_max, const RadialModel& unit_model,
                      double depth);

struct ForceFit {
  double force = 0;        // F_B
  double depth = 0;        // the depth used (fixed or fitted)
  double relative_residual = 0;  // ||p - F_B m|| / ||p|| over the profile bins
};

// F_B minimising sum_k (p_k - F m_k)^2 over the profile bins (closed form:
// F_B = sum p m / sum m^2), depth fixed by the geometry.
ForceFit fit_force(const Profile& measured, const Profile& unit_model);
ForceFit fit_force(const ScalarMap& map, double bin, double r_max, const RadialModel& unit_model,
                   double depth);
// Depth free in [depth_lo, depth_hi]: golden-section search of the residual
// left after the closed-form F_B at each depth.
ForceFit fit_force_free_depth(const ScalarMap& map, double bin, double r_max, const RadialModel& unit_model,
                              double depth_lo, double depth_hi);

// Displacements sampled at points (x, y, z) of the toolkit frame.
struct DisplacementSamples {
  std::vector<double> x, y, z, ux, uy, uz;
  std::size_t size() const { return x.size(); }
};

struct ElasticFit {
  double nu = 0;
  double shear_modulus = 0;
  double offset_z = 0;      // rigid vertical translation, when fitted
  double relative_residual = 0;  // ||u - u_fit|| / ||u||
  std::size_t points = 0;
};

// Boussinesq displacements are linear in a = 1/G and b = (1 - 2nu)/G, since
// 2(1 - nu) = 1 + (1 - 2nu) (docs/model.md §7):
//   u_x = (F/4pi) [ a x zeta/rho^3 - b x/(rho (rho + zeta)) ]        (u_y alike)
//   u_z = -(F/4pi) [ a (zeta^2/rho^3 + 1/rho) + b/rho ]   (+ c, a rigid offset, optional)
// so (a, b[, c]) follow from linear least squares over every component of
// every point farther than exclude_radius from the load point (0, 0, z_load);
// then G = 1/a, nu = (1 - b/a)/2. Throws std::runtime_error when a <= 0
// (no elastic fit exists).
ElasticFit fit_poisson_and_shear(const DisplacementSamples& u, double force, double z_load,
                                 double exclude_radius, bool rigid_offset = false);

// The linear regime of a force sweep: the longest run of consecutive forces
// (sorted) whose ratios F_B/F_app stay within a factor 1 + tolerance of each
// other.
struct LinearRegime {
  bool found = false;
  double force_lo = 0, force_hi = 0;
  double mean_ratio = 0;
  std::size_t count = 0;
};
LinearRegime linear_regime(std::vector<double> applied, std::vector<double> fitted, double tolerance = 0.05);

}  // namespace cvd::compare
