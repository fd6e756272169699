#pragma once
// The FEM's neutral description of the box (fem::BoxScene) from a DEM scene:
// the inner sides, the height of the load point (the top particle centres,
// dem::derive(...).top_height), the load, the walls' friction and the
// contact law. The one place where the DEM's config meets the FEM's.
#include "app/scene.hpp"
#include "dem/config.hpp"
#include "dem/derived.hpp"
#include "fem/box_problem.hpp"

namespace cvd::app {

inline fem::BoxScene fem_box_scene(const dem::DemConfig& dem) {
  const dem::DerivedNumbers n = dem::derive(dem);
  fem::BoxScene s;
  s.box = {n.lx, n.ly, n.top_height};
  s.load_force = dem.load.force;
  auto mu = [&](dem::Wall w) { return dem.wall[static_cast<int>(w)].mu; };
  s.wall_friction[fem::BoundaryId::base] = mu(dem::Wall::base);
  s.wall_friction[fem::BoundaryId::xlo] = mu(dem::Wall::xlo);
  s.wall_friction[fem::BoundaryId::xhi] = mu(dem::Wall::xhi);
  s.wall_friction[fem::BoundaryId::ylo] = mu(dem::Wall::ylo);
  s.wall_friction[fem::BoundaryId::yhi] = mu(dem::Wall::yhi);
  s.kn = dem.contact.kn;
  s.kt = dem.contact.kt;
  s.mu = dem.contact.mu;
  s.diameter = dem.particle.diameter;
  return s;
}

// The scene as the FEM stages read it (fem_box_scene above, cvd fem): the
// keys they do not read at their defaults (the name, the DEM's protocol and
// route, its vacancies, the load's ramp, the comparison's settings) and the
// force at `force`. Two scenes equal here have FEM stages equal but for the
// ratio of their forces (docs/fem.md, "Reuse across runs").
inline Scene fem_identity(Scene s, double force) {
  const Scene defaults;
  s.name = defaults.name;
  s.dem.protocol = defaults.dem.protocol;
  s.dem.box.vacancy_fraction = defaults.dem.box.vacancy_fraction;
  s.dem.box.vacancy_seed = defaults.dem.box.vacancy_seed;
  s.dem.load.ramp_steps = defaults.dem.load.ramp_steps;
  s.dem.load.force = force;
  s.compare = defaults.compare;
  return s;
}

}  // namespace cvd::app
