#pragma once
// Element sizes graded toward the load axis, the same rule meshes/box.geo
// applies (keep the two in step): a uniform fine zone of half-width w with
// steps h0 around the axis (or under the top), then steps growing by the
// ratio q up to h1, then uniform h1 to the wall. A last step shorter than
// half a step is merged into its neighbour.
#include <vector>

namespace cvd::fem {

inline constexpr double grading_ratio = 1.3;
// Half-width of the fine zone around the load axis, in load radii (the
// disc and the field just outside it stay at load_element_size).
inline constexpr double fine_zone_load_radii = 1.5;

// Steps from the axis (index 0) out to the distance `length`.
std::vector<double> graded_half_steps(double length, double h0, double h1, double w,
                                      double q = grading_ratio);

// How many steps graded_half_steps gives, without building them: the
// uniform steps of h1 are counted in closed form, so that a mesh far too
// large to build can still be counted (cost estimates).
double graded_half_step_count(double length, double h0, double h1, double w, double q = grading_ratio);

// Steps over a whole side of length L centred on the axis: the mirrored half
// steps, so that a node lies on the axis.
std::vector<double> graded_side_steps(double side, double h0, double h1, double w,
                                      double q = grading_ratio);

// The largest element thickness through the height: `requested` when
// positive (fem.vertical_element_size), else element_size but no more than
// H / 12. The base stress is sampled from the displacement gradient at the
// boundary, whose error goes as the square of the element thickness there:
// with H/6 the 100 d box's base sigma_zz sat 1.8 % (sliding) and
// 1.1 % (bonded) off the analytic layer near the axis; with H/12, 0.47 % and
// 0.53 % (bench/fem/convergence.py --layer). The lateral size alone does not
// refine the base, so convergence studies must refine this one too.
double vertical_element_size(double element_size, double height, double requested = 0);

// Steps from the base (z = 0) to the top (z = H), finest under the top.
std::vector<double> graded_height_steps(double height, double h0, double h1, double w,
                                        double q = grading_ratio);

}  // namespace cvd::fem
