#include "dem/derived.hpp"

#include "dem/size_dispersity.hpp"
#include "dem/vacancies.hpp"

#include <algorithm>
#include <cmath>

namespace cvd::dem {

double site_diameter(const ParticleParameters& p) {
  return p.size.spread > 0 ? p.diameter * largest_diameter_ratio(p.size) : p.diameter;
}

double lattice_constant(const ParticleParameters& p) { return std::sqrt(2.0) * site_diameter(p); }

double box_side(int n, const ParticleParameters& p) {
  return (n - 0.5) * lattice_constant(p) + site_diameter(p);
}

double top_centre_height(const BoxParameters& b, const ParticleParameters& p) {
  return 0.5 * site_diameter(p) + (b.layers - 1) * 0.5 * lattice_constant(p);
}

double smallest_diameter(const ParticleParameters& p) {
  return p.size.spread > 0 ? p.diameter * smallest_diameter_ratio(p.size) : p.diameter;
}

double mass_of_diameter(const ParticleParameters& p, double diameter) {
  const double r = diameter / p.diameter;
  return p.size.spread > 0 ? p.mass * (r * r * r) : p.mass;
}

long particle_count(const BoxParameters& b) { return 2L * b.nx * b.ny * b.layers; }

long top_layer_count(const BoxParameters& b) { return 2L * b.nx * b.ny; }

double collision_time(double kn, double gamma_n, double m_eff) {
  const double w2 = kn / m_eff - 0.25 * gamma_n * gamma_n;
  return w2 > 0 ? M_PI / std::sqrt(w2) : 0.0;
}

double restitution(double gamma_n, double t_c) {
  return t_c > 0 ? std::exp(-0.5 * gamma_n * t_c) : 0.0;
}

namespace {
double damped_central_difference_bound(double stiffness, double mode_mass, double rate) {
  const double w = std::sqrt(stiffness / mode_mass);
  const double z = rate / (2.0 * w);
  return 2.0 / w * (std::sqrt(1.0 + z * z) - z);
}
}  // namespace

double contact_stability_bound(const ContactParameters& c, double mass, double radius,
                               bool wall) {
  const double inertia = 0.4 * mass * radius * radius;
  const int bodies = wall ? 1 : 2;
  const double m_normal = mass / bodies;
  const double m_tangential = 1.0 / (bodies * (1.0 / mass + radius * radius / inertia));
  // Damping forces are m_eff * gamma * v with m_eff the normal mode's mass, so
  // the tangential mode decays at gamma_t * m_eff / m_t.
  double bound = damped_central_difference_bound(c.kn, m_normal, c.gamma_n);
  if (c.kt > 0)
    bound = std::min(bound, damped_central_difference_bound(
                                c.kt, m_tangential, c.gamma_t * m_normal / m_tangential));
  return bound;
}

DerivedNumbers derive(const DemConfig& c) {
  DerivedNumbers n;
  const auto& p = c.particle;
  n.particles = particle_count(c.box) - vacancy_count(c.box);
  n.vacancies = vacancy_count(c.box);
  n.top_layer = top_layer_count(c.box);
  n.lattice_constant = lattice_constant(p);
  n.lx = box_side(c.box.nx, p);
  n.ly = box_side(c.box.ny, p);
  n.top_height = top_centre_height(c.box, p);
  n.site_diameter = site_diameter(p);
  n.packing_height = n.top_height + 0.5 * n.site_diameter;
  n.t_c_pair = collision_time(c.contact.kn, c.contact.gamma_n, 0.5 * p.mass);
  n.e_pair = restitution(c.contact.gamma_n, n.t_c_pair);
  // The wall values are reported for the base; side walls share its law unless overridden.
  const auto& base = c.wall[static_cast<int>(Wall::base)];
  n.t_c_wall = collision_time(base.kn, base.gamma_n, p.mass);
  n.e_wall = restitution(base.gamma_n, n.t_c_wall);
  n.dt = c.protocol.dt;
  // The fastest contact is the smallest sphere's (equal spheres: d, m).
  const double d_min = smallest_diameter(p), m_min = mass_of_diameter(p, d_min), radius = 0.5 * d_min;
  n.dt_bound = contact_stability_bound(c.contact, m_min, radius, false);
  for (const auto& w : c.wall)
    n.dt_bound = std::min(n.dt_bound, contact_stability_bound(w, m_min, radius, true));
  n.dt_over_bound = n.dt / n.dt_bound;
  return n;
}

}  // namespace cvd::dem
