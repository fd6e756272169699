#pragma once
// One force call: pair contacts over the Verlet list, then the walls, then
// gravity and the external load, in the order LAMMPS applies them (pair
// style first, then the fixes in input order: walls, gravity, addforce).
#include <array>
#include <vector>

#include "common/vec3.hpp"
#include "dem/config.hpp"
#include "dem/contact_law.hpp"
#include "dem/neighbour_list.hpp"
#include "dem/packing.hpp"
#include "dem/particles.hpp"

namespace cvd::dem {

struct ForceField {
  law::Params pair;
  std::array<law::Params, wall_count> wall;
  std::array<WallPlane, wall_count> planes;
  double gravity = 1.0;  // acceleration along -z [g]
};

ForceField make_force_field(const DemConfig& c, double dt);

// Scratch of the serial force call (kept for its callers; holds nothing now).
struct ForceScratch {
  int threads = 1;
};

struct ForceStats {
  double max_overlap = 0;  // largest overlap of any contact [d]
};

// Fills p.f and p.t, serially. update = false is LAMMPS' setup call:
// histories are not advanced (the Coulomb cap may still rescale them).
ForceStats compute_forces(Particles& p, NeighbourList& nl, const ForceField& ff, bool update,
                          ForceScratch& scratch);

// Pair contacts of particles i in [begin, end) (each pair once, i < j),
// added into the given arrays; returns the largest overlap.
double pair_forces(const Particles& p, PairList& pl, const law::Params& lp, bool update,
                   int begin, int end, double* fx, double* fy, double* fz, double* tx,
                   double* ty, double* tz);

// Six force/torque arrays: fx fy fz tx ty tz.
struct ForceArrays {
  double *fx, *fy, *fz, *tx, *ty, *tz;
};

// Walls (in wall order), gravity and the load on particle i, added to p.f
// and p.t after its pair forces; returns the largest wall overlap.
double body_forces(Particles& p, NeighbourList& nl, const ForceField& ff, bool update, int i);
// The same for particles [begin, end): walls over their lists, then gravity
// and the load (per particle the same operations in the same order).
double body_forces(Particles& p, NeighbourList& nl, const ForceField& ff, bool update,
                   int begin, int end);

// Gravity (fix gravity) and the load (fix addforce) on particles [begin, end).
void gravity_and_load(Particles& p, double gravity, int begin, int end);

// The signed distance along wall w's axis from its plane to a centre whose
// coordinate on that axis is c (LAMMPS fix wall/gran's dx, dy or dz).
inline double wall_distance(const WallPlane& w, double c) {
  return w.sign > 0 ? c - w.position : -(w.position - c);
}

// The signed distance vector from wall w's plane to particle i's centre
// (LAMMPS fix wall/gran dx, dy, dz), zero off the wall's axis.
inline Vec3 wall_offset(const WallPlane& w, double x, double y, double z) {
  Vec3 d{0, 0, 0};
  d[w.axis] = wall_distance(w, w.axis == 0 ? x : w.axis == 1 ? y : z);
  return d;
}

}  // namespace cvd::dem
