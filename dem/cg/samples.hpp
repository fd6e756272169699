#pragma once
// Where the fields are evaluated: a structured lattice (planes from
// dem/cg/grid.hpp, 3D boxes) or an arbitrary list of points. Only these
// points are evaluated.
#include <array>
#include <cstddef>
#include <vector>

#include "dem/cg/grid.hpp"

namespace cvd::cg {

// point(i, j, k) = origin + i axis[0] + j axis[1] + k axis[2], stored at
// i + n[0] (j + n[1] k). The axes are mutually orthogonal (checked), so the
// points near a segment form an index box.
struct Lattice {
  Vec3 origin{};
  std::array<Vec3, 3> axis{};
  std::array<int, 3> n{1, 1, 1};
  std::size_t size() const {
    return static_cast<std::size_t>(n[0]) * static_cast<std::size_t>(n[1]) * static_cast<std::size_t>(n[2]);
  }
  Vec3 point(std::size_t index) const;
};

// A planar grid as a lattice with one layer (node order i + nu j kept).
Lattice lattice_of(const Grid& g);

// The box [lo, hi] at the given spacing, vertex-centred like grid.hpp
// (n = max(1, round(L/h)) intervals per side, both ends included).
Lattice box_lattice(const Vec3& lo, const Vec3& hi, double spacing);

struct Samples {
  bool structured = true;
  Lattice lattice;            // when structured
  std::vector<Vec3> points;  // otherwise
  std::size_t size() const { return structured ? lattice.size() : points.size(); }
  Vec3 point(std::size_t i) const { return structured ? lattice.point(i) : points[i]; }
  static Samples of(const Lattice& l) { return Samples{true, l, {}}; }
  static Samples of(std::vector<Vec3> p) { return Samples{false, {}, std::move(p)}; }
};

}  // namespace cvd::cg
