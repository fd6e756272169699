#pragma once
// The FCC array in the open-top box (docs/model.md §2) and the box's walls.
#include <array>
#include <vector>

#include "dem/config.hpp"
#include "dem/particles.hpp"

namespace cvd::dem {

// A flat wall: the plane coordinate[axis] = position; particles live on the
// side where sign * (coordinate - position) > 0.
struct WallPlane {
  int axis;         // 0 x, 1 y, 2 z
  double position;  // [d]
  double sign;      // +1: particles above/right of the plane, -1: below/left
};

// The five walls in dem::Wall order: base z = 0, sides at x, y = -+ L/2.
std::array<WallPlane, wall_count> box_walls(const DemConfig& c);

// Particles on the FCC sites at rest (index order: strips along y, each
// layer by layer from the base; see packing.cpp), (001) layers a/2 apart, the bottom layer touching the base, the outer lattice
// planes touching the side walls, box centred on x = y = 0. With
// box.vacancy_fraction > 0 the vacant sites (dem/vacancies.hpp) hold no
// particle; the load.particles loaded sites are never vacant. With
// box.size_spread > 0 the sites are site_diameter() apart and each holds a
// sphere of the diameter drawn for it (dem/size_dispersity.hpp) and the
// mass m (d_i/d)^3.
Particles fcc_packing(const DemConfig& c);

// The layer (1 = top) a particle of the packing belongs to, from its index
// (rebuilds the site list: for tests and setup, not loops).
int layer_from_top(const DemConfig& c, long index);

// Indices of the `count` top-layer particles nearest the axis x = y = 0
// (ties broken by the smaller row j, then column i), chosen on the exact
// integer lattice coordinates; ascending. Indices of fcc_packing(c) for
// count = c.load.particles (the vacancies keep exactly those sites).
std::vector<long> loaded_particles(const BoxParameters& b, int count);

// The first particle of `state` farther than half a diameter from the site
// of the same index in `sites` (-1: none; the whole count when the sizes
// differ). A settled or loaded packing stays within a small fraction of d of
// its site and two sites are d apart, so this tells whether a saved state
// numbers its particles as this build's packing does (the load and every
// later stage find particles by index). With spread sizes (the sites'
// radii unequal) the spheres settle farther than that from their sites, and
// the test is each particle's radius against its site's (drawn per site).
long first_particle_off_its_site(const Particles& sites, const Particles& state, double diameter);

}  // namespace cvd::dem
