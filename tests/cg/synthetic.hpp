#pragma once
// Constructed snapshots whose contact forces are known exactly, for the CG
// tests and benchmarks (before, and besides, real DEM packings).
#include <cmath>
#include <random>
#include <vector>

#include "dem/snapshot.hpp"

namespace cvd::cg::test {

using cvd::Vec3;

inline void add_particle(dem::Snapshot& s, const Vec3& x) {
  s.position.push_back(x);
  s.velocity.push_back({0, 0, 0});
  s.omega.push_back({0, 0, 0});
  s.force.push_back({0, 0, 0});
  s.torque.push_back({0, 0, 0});
  s.radius.push_back(0.5);
  s.mass.push_back(1.0);
}

// Touching unit spheres in vertical columns on a square lattice (spacing 1)
// standing on the base z = 0, under gravity g = 1 along -z; a downward force
// `load` on the top particle of the column nearest the axis. Statics is
// exact: the contact below a particle carries the weight above it plus the
// load. Lateral neighbours touch with zero force (not listed).
inline dem::Snapshot column_array(int nx, int ny, int layers, double load, int* loaded_top = nullptr) {
  dem::Snapshot s;
  const int cx = nx / 2, cy = ny / 2;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const bool loaded = i == cx && j == cy;
      const double x = i - 0.5 * (nx - 1), y = j - 0.5 * (ny - 1);
      const int first = static_cast<int>(s.size());
      for (int k = 0; k < layers; ++k) add_particle(s, {x, y, 0.5 + k});
      if (loaded && loaded_top) *loaded_top = first + layers - 1;
      for (int k = 1; k < layers; ++k) {
        // Contact between particle k (i, above) and k-1 (j): force on i is up.
        const double carried = (layers - k) + (loaded ? load : 0.0);
        dem::PairContact c;
        c.i = first + k;
        c.j = first + k - 1;
        c.force = {0, 0, carried};
        c.branch = {0, 0, 1};
        c.point = {x, y, static_cast<double>(k)};
        s.contacts.push_back(c);
      }
      dem::WallContact w;
      w.i = first;
      w.wall = 0;
      w.force = {0, 0, layers + (loaded ? load : 0.0)};
      w.branch = {0, 0, 0.5};
      w.point = {x, y, 0};
      s.wall_contacts.push_back(w);
    }
  return s;
}

// An FCC block (nearest-neighbour distance 1, cubic cell sqrt 2) with a
// contact on every nearest-neighbour pair carrying a random force (normal
// and tangential parts). Returns the snapshot and, through net_contact, the
// total contact force on every particle.
inline dem::Snapshot fcc_random_network(int cells_x, int cells_y, int cells_z, unsigned seed,
                                        std::vector<Vec3>* net_contact = nullptr,
                                        double tangential = 0.3) {
  dem::Snapshot s;
  const double a = std::sqrt(2.0);
  const Vec3 basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  for (int k = 0; k < cells_z; ++k)
    for (int j = 0; j < cells_y; ++j)
      for (int i = 0; i < cells_x; ++i)
        for (const auto& b : basis)
          add_particle(s, {a * (i + b[0]), a * (j + b[1]), a * (k + b[2]) + 0.5});
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const std::size_t n = s.size();
  if (net_contact) net_contact->assign(n, {0, 0, 0});
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const Vec3 r{s.position[i][0] - s.position[j][0], s.position[i][1] - s.position[j][1],
                   s.position[i][2] - s.position[j][2]};
      const double d2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
      if (std::abs(d2 - 1.0) > 1e-9) continue;
      const double fn = 1.0 + 0.5 * u(rng);
      dem::PairContact c;
      c.i = static_cast<std::int32_t>(i);
      c.j = static_cast<std::int32_t>(j);
      for (int q = 0; q < 3; ++q) c.force[q] = fn * r[q] + tangential * u(rng);
      c.branch = r;
      for (int q = 0; q < 3; ++q) c.point[q] = s.position[j][q] + 0.5 * r[q];
      s.contacts.push_back(c);
      if (net_contact)
        for (int q = 0; q < 3; ++q) (*net_contact)[i][q] += c.force[q], (*net_contact)[j][q] -= c.force[q];
    }
  return s;
}

}  // namespace cvd::cg::test
