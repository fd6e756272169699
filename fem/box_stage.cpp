#include "fem/box_stage.hpp"

#include <fmt/format.h>
#include <mpi.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>

#include "box_geo.hpp"
#include "fem/gmsh_mesh.hpp"
#include "fem/grading.hpp"
#include "fem/kernel_averaging.hpp"
#include "fem/locking.hpp"

namespace cvd::fem {
namespace {

namespace fs = std::filesystem;

int world_rank() {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  return rank;
}

const char* face_name(FaceCondition c) {
  switch (c) {
    case FaceCondition::free: return "free";
    case FaceCondition::bonded: return "bonded";
    case FaceCondition::sliding: return "sliding";
    case FaceCondition::prescribed: return "prescribed";
  }
  return "?";
}

const char* material_name(Material m) {
  switch (m) {
    case Material::isotropic: return "isotropic";
    case Material::cubic: return "cubic";
    case Material::lattice: return "lattice";
  }
  return "?";
}

// $CVD_MESH_DIR/box.geo if set; otherwise the template embedded at build time
// (meshes/box.geo, fem/box_geo.hpp), written beside the mesh so that the run
// directory records the exact geometry gmsh meshed.
std::string box_geo(const std::string& msh) {
  if (const char* dir = std::getenv("CVD_MESH_DIR")) return std::string(dir) + "/box.geo";
  const std::string geo = (fs::path(msh).parent_path() / "box.geo").string();
  std::ofstream out(geo);
  out << box_geo_template;
  if (!out.flush()) throw GmshError("cannot write " + geo);
  return geo;
}

// What fem.accuracy could not take as asked (fem/accuracy.hpp): below the
// error model's floor or finer than its finest measured mesh, or looser
// than its coarsest one gives. Empty when the request lay inside the model.
std::string accuracy_limit_note(const AccuracyChoice& a, int degree) {
  if (!a.limited) return "";
  const std::string element = degree == 2 ? "Q2" : "Q1";
  if (a.predicted_error > a.requested * (1 + 1e-9))
    return fmt::format("fem.accuracy = {} is finer than the error model can promise for {} (its floor or its "
                       "finest measured mesh): the finest measured mesh (scale {:.4g}) is used, with a predicted "
                       "base-peak error of {:.3g}",
                       a.requested, element, a.scale, a.predicted_error);
  return fmt::format("fem.accuracy = {} is looser than the coarsest measured {} mesh gives: that mesh (scale {:.4g}) "
                     "is used, with a predicted base-peak error of {:.3g}",
                     a.requested, element, a.scale, a.predicted_error);
}

// The problem and the warnings it adds to the scene's: the material's (its
// note of Q1 locking repeats the scene's warning, fem/locking.hpp, and is not
// given again) and what fem.accuracy could not take as asked.
ElasticProblem stage_problem(const BoxStageRequest& request, const std::string& msh, std::vector<std::string>& warnings,
                             std::vector<std::string>& to_give) {
  std::vector<std::string> material;
  ElasticProblem problem = box_problem(request.scene, request.config, msh, material);
  if (!displacement_near_incompressible(request.config)) to_give = material;
  warnings.insert(warnings.end(), material.begin(), material.end());
  if (request.config.accuracy.requested > 0) {
    const std::string note = accuracy_limit_note(request.config.accuracy, problem.degree);
    if (!note.empty()) {
      warnings.push_back(note);
      to_give.push_back(note);
    }
  }
  return problem;
}

// The stress at exactly the grid points, gathered on rank 0 and written
// there as <grid>.csv (with the slice's displacement).
void write_sampled_grid(const ElasticBox& solver, const StageGrid& grid, const fs::path& dir, int rank,
                        PartTimes& times) {
  PartTimer part;
  GridSample sample;
  try {
    sample = solver.sample_grid(grid.plane);
  } catch (const SolverFailure& e) {
    throw SolverFailure(fmt::format("grid {}: {}", grid.name, e.what()));
  }
  times.add("sampling", part.elapsed());
  if (rank != 0) return;
  part.restart();
  write_stress_csv((dir / (grid.name + ".csv")).string(), grid.points, sample.stress);
  if (grid.name == "slice_y0")
    write_displacement_csv((dir / "slice_y0_displacement.csv").string(), grid.points, sample.displacement);
  times.add("writing", part.elapsed());
}

// The grid's CG kernel average (fem/kernel_averaging.hpp) as
// smoothed_<grid>.csv, where the grid lies horizontal or on a side wall.
void write_kernel_averaged_grid(const ElasticBox& solver, const BoxStageRequest& request, const StageGrid& grid,
                                const fs::path& dir, int rank, PartTimes& times) {
  std::optional<std::vector<Stress6>> averaged;
  try {
    averaged = kernel_averaged_stress(solver, grid.plane, request.scene.box, request.omega, request.cutoff, times);
  } catch (const SolverFailure& e) {
    throw SolverFailure(fmt::format("grid {} (kernel average): {}", grid.name, e.what()));
  }
  if (rank != 0 || !averaged) return;
  PartTimer part;
  write_stress_csv((dir / ("smoothed_" + grid.name + ".csv")).string(), grid.points, *averaged);
  times.add("writing", part.elapsed());
}

// What summary.json records of the problem beside the solver's report.
void describe_problem(const BoxStageRequest& request, const ElasticProblem& problem, SummaryInfo& info) {
  info.material = material_name(request.config.material);
  info.constants = {problem.stiffness[0][0], problem.stiffness[0][1], problem.stiffness[3][3]};
  if (request.config.material == Material::lattice) info.lattice = lattice_network(request.scene);
  info.degree = problem.degree;
  info.mesh = request.config.mesh == MeshSource::gmsh ? "gmsh" : "dealii";
  info.box = request.scene.box;
  info.load_force = problem.load_force;
  info.load_radius = problem.load_radius;
  for (unsigned id = BoundaryId::base; id <= BoundaryId::top; ++id) info.faces[id] = face_name(problem.faces[id]);
  if (request.config.accuracy.requested > 0) info.accuracy = request.config.accuracy;
}

}  // namespace

void make_gmsh_mesh(const ElasticProblem& problem, const std::string& gmsh, int rank) {
  std::string error;
  if (rank == 0) {
    GmshBoxParameters g;
    g.lx = problem.box.lx;
    g.ly = problem.box.ly;
    g.height = problem.box.height;
    g.load_element_size = problem.mesh.load_element_size;
    g.element_size = problem.mesh.element_size;
    g.vertical_element_size = problem.mesh.vertical_element_size;
    g.fine_zone = problem.mesh.fine_zone_radius;
    g.grading = grading_ratio;
    try {
      run_gmsh_box(gmsh, box_geo(problem.mesh.msh_file), g, problem.mesh.msh_file);
    } catch (const GmshError& e) {
      error = e.what();
    }
  }
  int failed = error.empty() ? 0 : 1;
  MPI_Bcast(&failed, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (failed) throw GmshError(rank == 0 ? error : "gmsh failed on rank 0");
}


BoxStageResult run_box_stage(const BoxStageRequest& request, const std::string& dir_name, const BoxStageNotes& notes) {
  const int rank = world_rank();
  const fs::path dir(dir_name);
  BoxStageResult result;
  SummaryInfo& info = result.info;
  info.warnings = request.warnings;

  // The problem of the sizes fem.accuracy chose (or the scene gave), and its mesh.
  std::vector<std::string> to_give;
  result.problem = stage_problem(request, (dir / "box.msh").string(), info.warnings, to_give);
  const ElasticProblem& problem = result.problem;
  PartTimer part;
  if (request.config.mesh == MeshSource::gmsh) make_gmsh_mesh(problem, request.gmsh, rank);
  info.before_solve.add("gmsh", part.elapsed());
  if (rank == 0 && notes.warning)
    for (const std::string& w : to_give) notes.warning(w);

  ElasticBox solver(problem, notes.progress);
  solver.run();

  // The stresses on the grids, then their kernel averages; the base
  // traction; the ParaView pieces (every rank writes its own).
  PartTimes& times = info.after_solve;
  for (const StageGrid& grid : request.grids) write_sampled_grid(solver, grid, dir, rank, times);
  for (const StageGrid& grid : request.grids) write_kernel_averaged_grid(solver, request, grid, dir, rank, times);
  part.restart();
  const std::vector<BaseTraction> traction = solver.base_traction();
  times.add("sampling", part.elapsed());
  part.restart();
  if (rank == 0) write_base_traction_csv((dir / "base_traction.csv").string(), traction);
  times.add("writing", part.elapsed());
  part.restart();
  if (request.vtk) solver.write_vtu(dir.string(), "solution");
  times.add("vtu", part.elapsed());

  describe_problem(request, problem, info);
  result.report = solver.report();
  return result;
}

}  // namespace cvd::fem
