#include "fem/box_problem.hpp"

#include "fem/grading.hpp"

namespace cvd::fem {

FaceCondition face_condition(WallCondition requested, double wall_friction) {
  switch (requested) {
    case WallCondition::bonded: return FaceCondition::bonded;
    case WallCondition::sliding: return FaceCondition::sliding;
    case WallCondition::automatic: break;
  }
  return wall_friction > 0 ? FaceCondition::bonded : FaceCondition::sliding;
}

LatticeParameters lattice_network(const BoxScene& scene) {
  return lattice_parameters(scene.kn, scene.kt, scene.mu, scene.diameter);
}

ElasticProblem box_problem(const BoxScene& scene, const FemConfig& config, const std::string& msh_file,
                           std::vector<std::string>& warnings) {
  ElasticProblem p;
  p.box = scene.box;
  p.stiffness = stiffness_for(config, lattice_network(scene), warnings);
  p.degree = config.degree;
  // "auto" resolved here, so that the summary says what was solved.
  p.formulation = resolved_formulation(config.formulation, p.stiffness);
  if (p.formulation == Formulation::mixed) p.degree = 2;  // Taylor-Hood Q2-Q1
  p.faces[BoundaryId::base] = face_condition(config.base, scene.wall_friction[BoundaryId::base]);
  for (const unsigned id : {BoundaryId::xlo, BoundaryId::xhi, BoundaryId::ylo, BoundaryId::yhi})
    p.faces[id] = face_condition(config.sides, scene.wall_friction[id]);
  p.faces[BoundaryId::top] = FaceCondition::free;
  p.load_force = scene.load_force;
  p.load_radius = config.load_radius;
  p.mesh.source = config.mesh;
  p.mesh.msh_file = msh_file;
  p.mesh.element_size = config.element_size;
  p.mesh.load_element_size = config.load_element_size;
  p.mesh.vertical_element_size = vertical_element_size(config.element_size, p.box.height,
                                                      config.vertical_element_size);
  p.mesh.fine_zone_radius = fine_zone_load_radii * config.load_radius;
  p.mesh.global_refinements = config.global_refinements;
  p.mesh.load_refinements = config.load_refinements;
  p.mesh.adaptive_cycles = config.adaptive_cycles;
  p.solver.kind = config.solver;
  p.solver.tolerance = config.tolerance;
  p.solver.max_iterations = config.max_iterations;
  return p;
}

}  // namespace cvd::fem
