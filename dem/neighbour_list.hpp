#pragma once
// Neighbour search: a cell list builds a half Verlet list (each pair once,
// i < j) of pairs closer than R_i + R_j + skin, and per-wall lists of the
// particles closer than R + skin to each wall. The lists are rebuilt when
// some particle has moved more than skin/2 since the last build (the LAMMPS
// `neigh_modify check yes` rule), and the shear history of every pair still
// listed is carried over to the new list.
#include <array>
#include <vector>

#include "dem/config.hpp"
#include "dem/packing.hpp"
#include "dem/particles.hpp"

namespace cvd::dem {

// CSR half list: the neighbours of i are j[offset[i] .. offset[i+1]), sorted,
// all > i; shear holds three history components per entry.
struct PairList {
  std::vector<int> offset;
  std::vector<int> j;
  std::vector<double> shear;
  std::size_t pairs() const { return j.size(); }
};

// Particles near one wall; the wall's history is kept per particle.
struct WallList {
  std::vector<int> near;        // particle indices, ascending
  std::vector<double> shear;    // 3 per particle (all particles)
};

class NeighbourList {
 public:
  NeighbourList(double skin, int threads) : skin_(skin), threads_(threads) {}

  // Build (or rebuild, carrying history) from the current positions.
  void build(const Particles& p, const std::array<WallPlane, wall_count>& walls);
  // True when some particle moved more than skin/2 since the last build.
  bool needs_rebuild(const Particles& p) const;

  PairList& pairs() { return pairs_; }
  const PairList& pairs() const { return pairs_; }
  std::array<WallList, wall_count>& walls() { return walls_; }
  const std::array<WallList, wall_count>& walls() const { return walls_; }
  long builds() const { return builds_; }
  // Positions at the last build.
  const std::vector<double>& state_x0() const { return x0_; }
  const std::vector<double>& state_y0() const { return y0_; }
  const std::vector<double>& state_z0() const { return z0_; }
  // Bit w set: particle i is listed near wall w.
  const std::vector<unsigned char>& wall_mask() const { return wall_mask_; }

  // Everything the list's future depends on, for checkpoints: the lists with
  // their histories and the positions of the last build (which decide when
  // the next rebuild happens).
  struct State {
    PairList pairs;
    std::array<WallList, wall_count> walls;
    std::vector<double> x0, y0, z0;
    long builds = 0;
  };
  State state() const { return {pairs_, walls_, x0_, y0_, z0_, builds_}; }
  void restore(State s) {
    pairs_ = std::move(s.pairs);
    walls_ = std::move(s.walls);
    x0_ = std::move(s.x0);
    y0_ = std::move(s.y0);
    z0_ = std::move(s.z0);
    builds_ = s.builds;
    update_wall_mask(x0_.size());
  }
  double skin() const { return skin_; }

 private:
  double skin_;
  int threads_;
  long builds_ = 0;
  PairList pairs_;
  std::array<WallList, wall_count> walls_;
  std::vector<double> x0_, y0_, z0_;  // positions at the last build
  std::vector<unsigned char> wall_mask_;
  void update_wall_mask(std::size_t n);
};

}  // namespace cvd::dem
