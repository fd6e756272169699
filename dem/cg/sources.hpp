#pragma once
// What a snapshot contributes to the coarse-grained fields (docs/model.md §6),
// flattened for the evaluation loops: one segment per contact carrying the
// dyad f (x) b, one point per particle carrying mass, momentum and m v v.
#include <array>
#include <vector>

#include "dem/cg/kernel.hpp"
#include "dem/snapshot.hpp"

namespace cvd::cg {

// sigma_ab += f_a b_b psi(r): the branch b runs from start to start - b.
struct Segment {
  Vec3 start{};                   // x_i
  Vec3 end{};                     // start - branch (x_j, or the wall contact point)
  Branch branch{};                 // b with |b|, 1/|b| (kernel.hpp)
  std::array<double, 9> values{};  // the dyad f_a b_b, row-major (a, b)
};

// Vec3 values of one particle: m, m v (3), m v_a v_b (xx, yy, zz, xy, xz, yz).
struct ParticleSource {
  Vec3 start{};  // the centre
  Vec3 end{};    // = start (a point)
  std::array<double, 10> values{};
};

// Pair contacts (branch r_ij = x_i - x_j, force on i) and wall contacts
// (branch from the contact point to the centre, at full weight), in the
// snapshot's order.
std::vector<Segment> contact_segments(const dem::Snapshot& s, bool include_walls = true);

std::vector<ParticleSource> particle_sources(const dem::Snapshot& s);

}  // namespace cvd::cg
