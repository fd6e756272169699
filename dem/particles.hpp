#pragma once
// Particle data, one array per field (HOOMD-style structure of arrays), so
// that the force loop streams only what it reads.
#include <cstddef>
#include <vector>

namespace cvd::dem {

struct Particles {
  std::vector<double> x, y, z;     // centre [d]
  std::vector<double> vx, vy, vz;  // velocity [sqrt(g d)]
  std::vector<double> wx, wy, wz;  // angular velocity [sqrt(g/d)]
  std::vector<double> fx, fy, fz;  // net force of the last force call [mg]
  std::vector<double> tx, ty, tz;  // net torque [mgd]
  std::vector<double> radius, mass;
  std::vector<double> fext_z;      // constant external force along z (the load) [mg]

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n) {
    for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz,
                    &radius, &mass, &fext_z})
      v->assign(n, 0.0);
  }
};

}  // namespace cvd::dem
