#pragma once
// Numbers that follow from a DemConfig and that every scene prints
// (docs/model.md §1-§2): geometry, collision times, restitution, stability.
#include "dem/config.hpp"

namespace cvd::dem {

// The nearest-neighbour distance s of the lattice sites (docs/model.md §2):
// d for equal spheres; with spread sizes the largest diameter the
// distribution can give (dem/size_dispersity.hpp), so that the drawn
// spheres start without overlap.
double site_diameter(const ParticleParameters& p);

// Cubic lattice constant a = sqrt(2) s of the FCC array.
double lattice_constant(const ParticleParameters& p);

// Inner side length of a box holding n lattice constants: (n - 1/2) a + s.
double box_side(int n, const ParticleParameters& p);

// Height of the top site centres above the base: s/2 + (layers-1) a/2.
double top_centre_height(const BoxParameters& b, const ParticleParameters& p);

// The smallest diameter the size distribution can give (d for equal spheres).
double smallest_diameter(const ParticleParameters& p);

// The mass of a sphere of the given diameter at the density of the mean
// sphere: m (diameter/d)^3 (docs/model.md §1); m for equal spheres.
double mass_of_diameter(const ParticleParameters& p, double diameter);

// Sites of the array: 2 n_x n_y per layer (docs/model.md §2: 28 n^2 for 14
// layers); the particles are these less the vacancies (DerivedNumbers).
long particle_count(const BoxParameters& b);

// Sites in the top layer.
long top_layer_count(const BoxParameters& b);

// Damped collision time t_c = pi / sqrt(k_n/m_eff - (gamma_n/2)^2);
// returns 0 for an overdamped contact (no rebound).
double collision_time(double kn, double gamma_n, double m_eff);

// Normal restitution e = exp(-gamma_n t_c / 2).
double restitution(double gamma_n, double t_c);

// Critical step of velocity Verlet for one contact, the tightest of its
// normal and tangential modes: dt_crit = (2/w) (sqrt(1+z^2) - z), the
// central-difference bound of a damped oscillator (Belytschko et al.,
// Nonlinear Finite Elements, eq. 6.2.17), with w^2 = k/m_mode and
// z = gamma/(2 w). The tangential mode's mass includes rotation:
// 1/m_t = sum over bodies (1/m + R^2/I), I = 0.4 m R^2.
double contact_stability_bound(const ContactParameters& c, double mass, double radius,
                               bool wall);

struct DerivedNumbers {
  long particles = 0;           // sites less vacancies
  long vacancies = 0;
  long top_layer = 0;
  double lattice_constant = 0;
  double site_diameter = 0;     // nearest-neighbour distance of the sites [d]
  double lx = 0, ly = 0;        // inner box sides [d]
  double top_height = 0;        // top particle centres above the base [d]
  double packing_height = 0;    // top of the packing [d]
  double t_c_pair = 0, t_c_wall = 0;
  double e_pair = 0, e_wall = 0;
  double dt = 0;                // the time step used
  double dt_bound = 0;          // the smallest contact stability bound (of the smallest sphere)
  double dt_over_bound = 0;
};

DerivedNumbers derive(const DemConfig& c);

}  // namespace cvd::dem
