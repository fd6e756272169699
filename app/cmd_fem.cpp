// `cvd fem SCENE -o DIR`: the finite-element stage (docs/model.md §7). Meshes
// the scene's box (gmsh on meshes/box.geo, or deal.II's generator), solves
// the elastic problem (MPI through deal.II when started under mpirun) and
// writes DIR/fem/: the stress on the CG grids (<grid>.csv), the slice
// displacement, the base traction map, solution.pvtu and summary.json; and
// for every horizontal grid the same stress averaged with the CG kernel in
// 3-D (smoothed_<grid>.csv), the like-with-like partner of the DEM's map.
#include <fmt/format.h>
#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <fstream>
#include <iostream>

#include "app/command_registry.hpp"
#include "app/errors.hpp"
#include "app/fem_gmsh.hpp"
#include "app/run_directory.hpp"
#include "app/scene.hpp"
#include "compare/run_dir_io.hpp"
#include "build_info.hpp"
#include "dem/cg/grid.hpp"
#include "app/fem_box_scene.hpp"
#include "fem/box_problem.hpp"
#include "fem/grading.hpp"
#include "fem/kernel_averaging.hpp"
#include "fem/mpi_session.hpp"
#include "fem/output.hpp"

namespace cvd::app {
namespace {

namespace fs = std::filesystem;

fem::PlanarGrid planar_of(const cg::Grid& g) { return {g.origin, g.du, g.dv, g.nu, g.nv}; }

const char* face_name(fem::FaceCondition c) {
  switch (c) {
    case fem::FaceCondition::free: return "free";
    case fem::FaceCondition::bonded: return "bonded";
    case fem::FaceCondition::sliding: return "sliding";
    case fem::FaceCondition::prescribed: return "prescribed";
  }
  return "?";
}

// What fem.accuracy could not take as asked (fem/accuracy.hpp): below the
// error model's floor or finer than its finest measured mesh, or looser
// than its coarsest one gives. Empty when the request lay inside the model.
std::string accuracy_limit_note(const fem::AccuracyChoice& a, int degree) {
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

int run_fem(const std::string& scene_path, const std::string& out_dir) {
  const Scene scene = parse_scene_file(scene_path);
  if (!scene.fem.enabled) {
    std::cerr << "fem: disabled by fem.enabled = false; nothing written\n";
    return 0;
  }
  fem::MpiSession mpi;
  const int rank = mpi.rank();
  const bool terminal = rank == 0 && isatty(STDERR_FILENO);
  auto progress = [terminal](const std::string& m) {
    if (terminal) std::cerr << "fem: " << m << "\n";
  };
  if (rank == 0)
    for (const auto& w : scene.warnings) std::cerr << "warning: " << w << "\n";

  // Every rank writes into DIR/.fem.partial, which rank 0 renames to
  // DIR/fem when the stage is complete (and removes if it fails).
  const fs::path dir = partial_stage_directory(out_dir, "fem");
  const fs::path resolved = fs::path(out_dir) / "scene.resolved.toml";
  std::optional<RunDirectoryLock> lock;  // rank 0 writes, and holds the lock
  std::optional<StageDirectory> stage;
  if (rank == 0) {
    lock.emplace(out_dir);
    // The FEM of another scene than the run's in DIR would mix two runs.
    if (fs::exists(resolved)) {
      const Scene there = parse_scene_file(resolved.string());
      if (scene_hash(there) != scene_hash(scene))
        throw UsageError(fmt::format("{}: DIR holds a run of another scene than {}; give another -o DIR",
                                     resolved.string(), scene.source));
    }
    try {
      stage.emplace(out_dir, "fem");
    } catch (const fs::filesystem_error& e) {
      throw UsageError(fmt::format("cannot create {}: {}", dir.string(), e.code().message()));
    }
  }
  MPI_Barrier(MPI_COMM_WORLD);

  const fem::BoxScene box_scene = fem_box_scene(scene.dem);
  const fem::BoxSize box = box_scene.box;
  fem::SummaryInfo info;
  const std::string msh = (dir / "box.msh").string();
  std::vector<std::string> warnings = scene.warnings;
  fem::ElasticProblem problem;
  try {
    problem = fem::box_problem(box_scene, scene.fem, msh, warnings);
  } catch (const fem::MaterialError& e) {
    throw SceneError(scene.source, 0, "fem.material", e.what());
  }
  if (scene.fem.accuracy.requested > 0) {
    const std::string note = accuracy_limit_note(scene.fem.accuracy, problem.degree);
    if (!note.empty()) warnings.push_back(note);
  }
  // The mesh of the problem's sizes (chosen by fem.accuracy or given).
  fem::PartTimer part;
  if (scene.fem.mesh == fem::MeshSource::gmsh) make_gmsh_mesh(problem, msh, rank);
  info.before_solve.add("gmsh", part.elapsed());
  // The material's own warnings, unless the scene already said the same (locking).
  if (rank == 0)
    for (std::size_t k = scene.warnings.size(); k < warnings.size(); ++k) {
      const bool said = warnings[k].find("lock") != std::string::npos &&
                        std::any_of(scene.warnings.begin(), scene.warnings.end(), [](const std::string& w) {
                          return w.find("lock") != std::string::npos;
                        });
      if (!said) std::cerr << "warning: " << warnings[k] << "\n";
    }

  fem::ElasticBox solver(problem, progress);
  try {
    solver.run();
  } catch (const fem::SolverFailure& e) {
    throw RunFailure(e.what());
  }

  // Stresses at exactly the CG grid points (dem/cg/grid.hpp), gathered on
  // rank 0; then their kernel averages (fem/kernel_averaging.hpp) where the
  // grid is horizontal or on a side wall.
  const std::vector<cg::Grid> grids = cg::requested_grids(scene.cg, scene.dem);
  fem::PartTimes& times = info.after_solve;
  for (const auto& grid : grids) {
    part.restart();
    fem::GridSample sample;
    try {
      sample = solver.sample_grid(planar_of(grid));
    } catch (const fem::SolverFailure& e) {
      throw RunFailure(fmt::format("grid {}: {}", grid.name, e.what()));
    }
    times.add("sampling", part.elapsed());
    if (rank != 0) continue;
    part.restart();
    const std::vector<fem::Vec3> points = grid.points();
    fem::write_stress_csv((dir / (grid.name + ".csv")).string(), points, sample.stress);
    if (grid.name == "slice_y0")
      fem::write_displacement_csv((dir / "slice_y0_displacement.csv").string(), points, sample.displacement);
    times.add("writing", part.elapsed());
  }
  for (const auto& grid : grids) {
    std::optional<std::vector<fem::Stress6>> averaged;
    try {
      averaged = fem::kernel_averaged_stress(solver, planar_of(grid), box, scene.cg.omega, scene.cg.cutoff, times);
    } catch (const fem::SolverFailure& e) {
      throw RunFailure(fmt::format("grid {} (kernel average): {}", grid.name, e.what()));
    }
    if (rank != 0 || !averaged) continue;
    part.restart();
    fem::write_stress_csv((dir / ("smoothed_" + grid.name + ".csv")).string(), grid.points(), *averaged);
    times.add("writing", part.elapsed());
  }

  part.restart();
  const auto traction = solver.base_traction();
  times.add("sampling", part.elapsed());
  part.restart();
  if (rank == 0) fem::write_base_traction_csv((dir / "base_traction.csv").string(), traction);
  times.add("writing", part.elapsed());

  part.restart();
  if (scene.output.vtk) solver.write_vtu(dir.string(), "solution");
  times.add("vtu", part.elapsed());

  if (rank == 0) {
    info.scene_hash = scene_hash_text(scene_hash(scene));
    info.material = scene.fem.material == fem::Material::isotropic ? "isotropic"
                    : scene.fem.material == fem::Material::cubic   ? "cubic" : "lattice";
    info.constants = {problem.stiffness[0][0], problem.stiffness[0][1], problem.stiffness[3][3]};
    if (scene.fem.material == fem::Material::lattice) info.lattice = fem::lattice_network(box_scene);
    info.degree = problem.degree;
    info.mesh = scene.fem.mesh == fem::MeshSource::gmsh ? "gmsh" : "dealii";
    info.box = box;
    info.load_force = problem.load_force;
    info.load_radius = problem.load_radius;
    for (unsigned id = fem::BoundaryId::base; id <= fem::BoundaryId::top; ++id)
      info.faces[id] = face_name(problem.faces[id]);
    info.warnings = warnings;
    if (scene.fem.accuracy.requested > 0) info.accuracy = scene.fem.accuracy;
    fem::write_summary_json((dir / "summary.json").string(), solver.report(), info);
  }
  MPI_Barrier(MPI_COMM_WORLD);  // every rank's solution piece is written
  if (rank == 0) {
    stage->commit();
    if (!fs::exists(resolved)) compare::write_text_atomically(resolved.string(), resolved_scene_toml(scene) + "\n");
    const auto& r = solver.report();
    const auto& last = r.cycles.back();
    fmt::print("fem: {} cells, {} DOFs, {} ({} iterations, residual {:.2e}) on {} rank(s), {:.2f} s; "
               "reactions sum to {:.10g} of F_app = {:.6g}\n",
               last.cells, last.dofs, r.solver, last.iterations, last.residual, r.ranks,
               r.total_seconds, r.total_reaction[2], problem.load_force);
    if (const auto& a = scene.fem.accuracy; a.requested > 0)
      fmt::print("fem: fem.accuracy = {}: Q{} elements at scale {:.4g} of the measured mesh family (element_size "
                 "{:.4g}, load_element_size {:.4g}, vertical_element_size {:.4g}), predicted base-peak error {:.3g}\n",
                 a.requested, problem.degree, a.scale, problem.mesh.element_size, problem.mesh.load_element_size,
                 problem.mesh.vertical_element_size, a.predicted_error);
    std::string parts;
    for (const fem::PartTimes* t : std::initializer_list<const fem::PartTimes*>{&info.before_solve, &r.parts, &info.after_solve})
      for (const auto& [name, sec] : t->parts) parts += fmt::format(" {} {:.2f}/{:.2f}", name, sec.wall, sec.cpu);
    fmt::print("fem: seconds (wall/cpu, rank 0):{}\n", parts);
  }
  return 0;
}

bool registered = register_command(
    {"fem", "Finite-element solution of the scene's box (deal.II; MPI under mpirun)", 40,
     [](CLI::App& sub) -> std::function<int()> {
       auto scene = std::make_shared<std::string>();
       auto out = std::make_shared<std::string>("run");
       sub.add_option("scene", *scene, "Scene file (TOML)")->required();
       sub.add_option("-o,--output", *out, "Run directory (writes DIR/fem/)")
           ->check(output_directory());
       return [scene, out] { return run_fem(*scene, *out); };
     }});

}  // namespace
}  // namespace cvd::app
