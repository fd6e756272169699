#pragma once
// The DEM base-force map's own smoothing, applied to its continuum partners
// (like with like on the base, docs/model.md §6 and §8).
//
// cg/base_force.csv is the base's wall-contact forces smoothed IN THE PLANE
// (dem/cg/wall_force.cpp) with
//   phi_2(R) = exp(-R^2/w^2) / (pi w^2 (1 - exp(-c^2))),  |R| < c w
// (dem/cg/gaussian_kernel.hpp norm_2d),
// (c = cutoff in units of w), each source mirrored across the four edges of
// the map (the box walls) once, so that no force leaks out of the base: the
// map at p is  sum_n f_n K(p, x_n),  K(p, x) = sum over the images x' of x of
// phi_2(p - x').
//  - An FEM base: its consistent nodal reactions are point forces on the
//    base, the exact analogue of the DEM's contact forces, so they get the
//    same sum.
//  - An analytic base stress sigma(x) (the layer's, Boussinesq's at depth
//    H): the continuum sum, integral_box sigma(x) K(p, x) dx. With the images
//    this is the plain integral over the disc |x - p| < c w of sigma
//    reflected across the box edges (x -> 2 x_lo - x, x -> 2 x_hi - x;
//    exact while c w is below the box sides, which the DEM's images assume
//    too), done in polar coordinates about p.
// Each source's images integrate to one over the box, so the smoothed map
// integrates to the sources' total force (the FEM's reactions: F_app).
#include <cstdint>
#include <functional>
#include <vector>

#include "compare/profile.hpp"
#include "compare/radial_table.hpp"

namespace cvd::compare {

struct PlaneKernel {
  double omega = 1;   // w [d]
  double cutoff = 3;  // c [w]
  double x_lo = -0.5, x_hi = 0.5, y_lo = -0.5, y_hi = 0.5;  // the map's (the base's) edges [d]
};

// phi_2 at squared distance r2 (0 beyond c w).
double plane_kernel_weight(const PlaneKernel& k, double r2);

// Point forces f_n at (x_n, y_n) on the base -> force per area at the map's points.
struct PointForces {
  std::vector<double> x, y, f;
  std::size_t size() const { return f.size(); }
};
ScalarMap smooth_point_forces(const ScalarMap& points, const PointForces& sources, const PlaneKernel& k);

// The same sum as a fixed linear operator, for sources that keep their
// positions while their forces change (an FEM's base nodes, solve after
// solve in a fit): the weights K(p_i, x_n) are found once and stored sparse
// by source, and each set of forces costs one sparse product, added in the
// order smooth_point_forces adds them (so the two agree to the last bit).
class PointForceSmoothing {
 public:
  PointForceSmoothing(const ScalarMap& points, const std::vector<double>& source_x,
                      const std::vector<double>& source_y, const PlaneKernel& k);
  std::vector<double> apply(const std::vector<double>& forces) const;  // one force per source
  std::size_t weights() const { return weight_.size(); }

 private:
  std::size_t points_ = 0, sources_ = 0;
  std::vector<std::size_t> start_;   // source n's weights: [start_[n], start_[n + 1])
  std::vector<std::uint32_t> point_;
  std::vector<double> weight_;
};

// A force per area sigma(x, y) on the box -> its kernel average at the map's
// points: Gauss-Legendre in the radius (radial_nodes on [0, c w]) and the
// trapezoid rule in the angle (angles, periodic).
ScalarMap smooth_base_field(const ScalarMap& points, const std::function<double(double x, double y)>& sigma,
                            const PlaneKernel& k, int radial_nodes = 16, int angles = 96);

// The same for a force per area sigma(r) axisymmetric about the load axis
// (x = y = 0; the analytic base stresses). Where a point's disc lies inside
// the box no image is taken, and the average depends on |p| alone: the
// angular trapezoid rule integrates the smooth periodic ring exactly to
// round-off, whichever way the nodes are turned. Those points read it from
// a radial table (spacing table_step, 4-point interpolation) of the same
// quadrature along the x axis; the points near the walls are averaged
// directly. The table differs from the direct sum by ~ (table_step/H)^4 of
// the peak for a field of scale H: 1e-13 for the base stresses of a
// 14-layer box at the default step (tests/compare/base_force_smoothing_test.cpp).
ScalarMap smooth_radial_base_field(const ScalarMap& points, const std::function<double(double r)>& sigma,
                                   const PlaneKernel& k, int radial_nodes = 16, int angles = 96,
                                   double table_step = 0.005);
// The same with sigma a radial table (the comparison's references), called
// directly rather than through std::function.
ScalarMap smooth_radial_base_field(const ScalarMap& points, const RadialTable& sigma, const PlaneKernel& k,
                                   int radial_nodes = 16, int angles = 96, double table_step = 0.005);

}  // namespace cvd::compare
