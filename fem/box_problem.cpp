#include "fem/box_problem.hpp"

#include "dem/derived.hpp"
#include "fem/grading.hpp"

namespace cvd::fem {

BoxSize box_of(const dem::DemConfig& dem) {
  const auto n = dem::derive(dem);
  return {n.lx, n.ly, n.top_height};
}

FaceCondition face_condition(WallCondition requested, double wall_friction) {
  switch (requested) {
    case WallCondition::bonded: return FaceCondition::bonded;
    case WallCondition::sliding: return FaceCondition::sliding;
    case WallCondition::automatic: break;
  }
  return wall_friction > 0 ? FaceCondition::bonded : FaceCondition::sliding;
}

LatticeParameters lattice_network(const dem::DemConfig& dem) {
  return lattice_parameters(dem.contact.kn, dem.contact.kt, dem.contact.mu, dem.particle.diameter);
}

ElasticProblem box_problem(const dem::DemConfig& dem, const FemConfig& config,
                           const std::string& msh_file, std::vector<std::string>& warnings) {
  ElasticProblem p;
  p.box = box_of(dem);
  p.stiffness = stiffness_for(config, lattice_network(dem), warnings);
  p.degree = config.degree;
  auto wall_mu = [&](dem::Wall w) { return dem.wall[static_cast<int>(w)].mu; };
  p.faces[BoundaryId::base] = face_condition(config.base, wall_mu(dem::Wall::base));
  p.faces[BoundaryId::xlo] = face_condition(config.sides, wall_mu(dem::Wall::xlo));
  p.faces[BoundaryId::xhi] = face_condition(config.sides, wall_mu(dem::Wall::xhi));
  p.faces[BoundaryId::ylo] = face_condition(config.sides, wall_mu(dem::Wall::ylo));
  p.faces[BoundaryId::yhi] = face_condition(config.sides, wall_mu(dem::Wall::yhi));
  p.faces[BoundaryId::top] = FaceCondition::free;
  p.load_force = dem.load.force;
  p.load_radius = config.load_radius;
  p.mesh.source = config.mesh;
  p.mesh.msh_file = msh_file;
  p.mesh.element_size = config.element_size;
  p.mesh.load_element_size = config.load_element_size;
  p.mesh.vertical_element_size = vertical_element_size(config.element_size, p.box.height,
                                                      config.vertical_element_size);
  p.mesh.fine_zone_radius = 1.5 * config.load_radius;
  p.mesh.global_refinements = config.global_refinements;
  p.mesh.load_refinements = config.load_refinements;
  p.mesh.adaptive_cycles = config.adaptive_cycles;
  p.solver.kind = config.solver;
  p.solver.tolerance = config.tolerance;
  p.solver.max_iterations = config.max_iterations;
  return p;
}

}  // namespace cvd::fem
