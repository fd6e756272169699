// `cvd fem SCENE -o DIR`: the finite-element stage (docs/model.md §7) under
// MPI when started under mpirun. The stage itself (mesh, solve, the stress
// on the CG grids and its kernel averages, the base traction, solution.pvtu)
// is fem/box_stage.hpp's; the command gives it the scene's box and grids,
// owns the run directory and writes DIR/fem/summary.json.
#include <fmt/format.h>
#include <mpi.h>
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <optional>

#include "app/command_registry.hpp"
#include "app/errors.hpp"
#include "app/fem_box_scene.hpp"
#include "app/run_directory.hpp"
#include "app/scene.hpp"
#include "app/warnings.hpp"
#include "build_info.hpp"
#include "compare/run_dir_io.hpp"
#include "dem/cg/grid.hpp"
#include "fem/box_stage.hpp"
#include "fem/gmsh_mesh.hpp"
#include "fem/materials.hpp"
#include "fem/mpi_session.hpp"
#include "fem/output.hpp"

namespace cvd::app {
namespace {

namespace fs = std::filesystem;

// DIR/.fem.partial, where every rank writes; rank 0 holds the run
// directory's lock and renames it to DIR/fem when the stage is complete
// (and removes it if the stage fails). The FEM of another scene than the
// run's in DIR would mix two runs: refused.
class FemStageDirectory {
 public:
  FemStageDirectory(const std::string& out_dir, const Scene& scene, int rank)
      : path(partial_stage_directory(out_dir, "fem")) {
    if (rank == 0) {
      lock_.emplace(out_dir);
      const fs::path resolved = fs::path(out_dir) / "scene.resolved.toml";
      if (fs::exists(resolved)) {
        const Scene there = parse_scene_file(resolved.string());
        if (scene_hash(there) != scene_hash(scene))
          throw UsageError(fmt::format("{}: DIR holds a run of another scene than {}; give another -o DIR",
                                       resolved.string(), scene.source));
      }
      try {
        stage_.emplace(out_dir, "fem");
      } catch (const fs::filesystem_error& e) {
        throw UsageError(fmt::format("cannot create {}: {}", path.string(), e.code().message()));
      }
    }
    MPI_Barrier(MPI_COMM_WORLD);
  }
  void commit() { stage_->commit(); }  // rank 0

  const fs::path path;

 private:
  std::optional<RunDirectoryLock> lock_;
  std::optional<StageDirectory> stage_;
};

// The stage's request in the FEM's terms: the box (app/fem_box_scene.hpp),
// the scene's CG grids (dem/cg/grid.hpp) and kernel, the outputs asked for.
fem::BoxStageRequest fem_stage_request(const Scene& scene) {
  fem::BoxStageRequest r;
  r.scene = fem_box_scene(scene.dem);
  r.config = scene.fem;
  for (const cg::Grid& g : cg::requested_grids(scene.cg, scene.dem))
    r.grids.push_back({g.name, {g.origin, g.du, g.dv, g.nu, g.nv}, g.points()});
  r.omega = scene.cg.omega;
  r.cutoff = scene.cg.cutoff;
  r.vtk = scene.output.vtk;
  r.gmsh = build::gmsh;
  r.warnings = scene.warnings;
  return r;
}

// The stage's errors as the command reports them: a stiffness that is not
// positive definite is the scene's fem.material; the rest are failures.
fem::BoxStageResult run_stage(const Scene& scene, const fem::BoxStageRequest& request, const fs::path& dir,
                              const fem::BoxStageNotes& notes) {
  try {
    return fem::run_box_stage(request, dir.string(), notes);
  } catch (const fem::MaterialError& e) {
    throw SceneError(scene.source, 0, "fem.material", e.what());
  } catch (const fem::GmshError& e) {
    throw RunFailure(e.what());
  } catch (const fem::SolverFailure& e) {
    throw RunFailure(e.what());
  }
}

// What the stage did, in three lines: the solve, fem.accuracy's choice, the parts' seconds.
void print_stage(const Scene& scene, const fem::BoxStageResult& result) {
  const fem::SolveReport& r = result.report;
  const fem::ElasticProblem& problem = result.problem;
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
  for (const fem::PartTimes* t :
       std::initializer_list<const fem::PartTimes*>{&result.info.before_solve, &r.parts, &result.info.after_solve})
    for (const auto& [name, sec] : t->parts) parts += fmt::format(" {} {:.2f}/{:.2f}", name, sec.wall, sec.cpu);
  fmt::print("fem: seconds (wall/cpu, rank 0):{}\n", parts);
}

// The command: parse, open DIR/.fem.partial, run the stage, write
// summary.json and commit DIR/fem.
int run_fem(const std::string& scene_path, const std::string& out_dir) {
  const Scene scene = parse_scene_file(scene_path);
  if (!scene.fem.enabled) {
    std::cerr << "fem: disabled by fem.enabled = false; nothing written\n";
    return 0;
  }
  fem::MpiSession mpi;
  const int rank = mpi.rank();
  const bool terminal = rank == 0 && isatty(STDERR_FILENO);
  fem::BoxStageNotes notes;
  notes.progress = [terminal](const std::string& m) {
    if (terminal) std::cerr << "fem: " << m << "\n";
  };
  notes.warning = print_warning;
  if (rank == 0) print_warnings(scene.warnings);

  FemStageDirectory dir(out_dir, scene, rank);
  fem::BoxStageResult result = run_stage(scene, fem_stage_request(scene), dir.path, notes);
  if (rank == 0) {
    result.info.scene_hash = scene_hash_text(scene_hash(scene));
    fem::write_summary_json((dir.path / "summary.json").string(), result.report, result.info);
  }
  MPI_Barrier(MPI_COMM_WORLD);  // every rank's solution piece is written
  if (rank == 0) {
    dir.commit();
    const fs::path resolved = fs::path(out_dir) / "scene.resolved.toml";
    if (!fs::exists(resolved)) compare::write_text_atomically(resolved.string(), resolved_scene_toml(scene) + "\n");
    print_stage(scene, result);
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
