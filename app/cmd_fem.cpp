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
#include <chrono>
#include <filesystem>
#include <optional>
#include <fstream>
#include <iostream>

#include "app/command_registry.hpp"
#include "app/errors.hpp"
#include "app/run_directory.hpp"
#include "app/scene.hpp"
#include "compare/run_dir_io.hpp"
#include "box_geo.hpp"
#include "build_info.hpp"
#include "compare/map_smoothing.hpp"
#include "dem/cg/grid.hpp"
#include "fem/box_problem.hpp"
#include "fem/gmsh_mesh.hpp"
#include "fem/grading.hpp"
#include "fem/mpi_session.hpp"
#include "fem/output.hpp"

namespace cvd::app {
namespace {

namespace fs = std::filesystem;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The FEM stress on a CG grid averaged with the CG kernel
// (compare/map_smoothing.hpp), for a horizontal plane and a side wall alike:
// the grid is sampled again on the parallel planes moved by
// (nodes.z[k] - node_origin) along `direction` (up for a plane, whose nodes
// are heights; into the box for a wall, whose nodes are distances from it),
// and each component is averaged on the grid's own lattice `uniform` at
// `z_in_grid`. Collective (every rank samples); the result is on rank 0.
std::vector<fem::Stress6> kernel_averaged_stress(const fem::ElasticBox& solver, const cg::Grid& grid,
                                                 const compare::DepthNodes& nodes, const fem::Vec3& direction,
                                                 double node_origin, const compare::UniformGrid& uniform,
                                                 double z_in_grid, double omega, double cutoff, const char* node_name,
                                                 int rank) {
  std::vector<std::array<std::vector<double>, 6>> planes(nodes.z.size());
  for (std::size_t k = 0; k < nodes.z.size(); ++k) {
    fem::PlanarGrid planar{grid.origin, grid.du, grid.dv, grid.nu, grid.nv};
    for (std::size_t a = 0; a < 3; ++a) planar.origin[a] += direction[a] * (nodes.z[k] - node_origin);
    fem::GridSample sample;
    try {
      sample = solver.sample_grid(planar);
    } catch (const fem::SolverFailure& e) {
      throw RunFailure(fmt::format("grid {} at {} {}: {}", grid.name, node_name, nodes.z[k], e.what()));
    }
    if (rank != 0) continue;
    for (int c = 0; c < 6; ++c) {
      planes[k][c].resize(sample.stress.size());
      for (std::size_t p = 0; p < sample.stress.size(); ++p) planes[k][c][p] = sample.stress[p][c];
    }
  }
  std::vector<fem::Stress6> smoothed;
  if (rank != 0) return smoothed;
  smoothed.resize(grid.size());
  for (int c = 0; c < 6; ++c) {
    std::vector<std::vector<double>> component;
    for (auto& p : planes) component.push_back(std::move(p[c]));
    const auto avg = compare::kernel_average(uniform, nodes, component, z_in_grid, omega, cutoff);
    for (std::size_t p = 0; p < avg.size(); ++p) smoothed[p][c] = avg[p];
  }
  return smoothed;
}

const char* face_name(fem::FaceCondition c) {
  switch (c) {
    case fem::FaceCondition::free: return "free";
    case fem::FaceCondition::bonded: return "bonded";
    case fem::FaceCondition::sliding: return "sliding";
    case fem::FaceCondition::prescribed: return "prescribed";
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
  out << fem::box_geo_template;
  if (!out.flush()) throw fem::GmshError("cannot write " + geo);
  return geo;
}

// Rank 0 runs gmsh; every rank learns whether it worked (no rank waits forever).
void make_gmsh_mesh(const Scene& scene, const fem::BoxSize& box, const std::string& msh, int rank) {
  std::string error;
  if (rank == 0) {
    fem::GmshBoxParameters g;
    g.lx = box.lx;
    g.ly = box.ly;
    g.height = box.height;
    g.load_element_size = scene.fem.load_element_size;
    g.element_size = scene.fem.element_size;
    g.vertical_element_size =
        fem::vertical_element_size(scene.fem.element_size, box.height, scene.fem.vertical_element_size);
    g.fine_zone = 1.5 * scene.fem.load_radius;
    g.grading = fem::grading_ratio;
    try {
      fem::run_gmsh_box(build::gmsh, box_geo(msh), g, msh);
    } catch (const fem::GmshError& e) {
      error = e.what();
    }
  }
  int failed = error.empty() ? 0 : 1;
  MPI_Bcast(&failed, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (failed) throw RunFailure(rank == 0 ? error : "gmsh failed on rank 0");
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

  const fem::BoxSize box = fem::box_of(scene.dem);
  const std::string msh = (dir / "box.msh").string();
  if (scene.fem.mesh == fem::MeshSource::gmsh) make_gmsh_mesh(scene, box, msh, rank);

  std::vector<std::string> warnings = scene.warnings;
  fem::ElasticProblem problem;
  try {
    problem = fem::box_problem(scene.dem, scene.fem, msh, warnings);
  } catch (const fem::MaterialError& e) {
    throw SceneError(scene.source, 0, "fem.material", e.what());
  }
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

  // Stresses at exactly the CG grid points (dem/cg/grid.hpp), gathered on rank 0.
  auto t0 = std::chrono::steady_clock::now();
  for (const auto& grid : cg::requested_grids(scene.cg, scene.dem)) {
    const fem::PlanarGrid planar{grid.origin, grid.du, grid.dv, grid.nu, grid.nv};
    fem::GridSample sample;
    try {
      sample = solver.sample_grid(planar);
    } catch (const fem::SolverFailure& e) {
      throw RunFailure(fmt::format("grid {}: {}", grid.name, e.what()));
    }
    if (rank != 0) continue;
    const std::vector<fem::Vec3> points = grid.points();
    fem::write_stress_csv((dir / (grid.name + ".csv")).string(), points, sample.stress);
    if (grid.name == "slice_y0")
      fem::write_displacement_csv((dir / "slice_y0_displacement.csv").string(), points,
                                  sample.displacement);
  }
  // The CG kernel average of the FEM stress on each horizontal grid
  // (compare/map_smoothing.hpp): the grid sampled again at Gauss-Legendre
  // heights through the kernel's depth, inside the box 0 <= z <= H only, as
  // the DEM packing ends at its base.
  const double omega = scene.cg.omega, cutoff = scene.cg.cutoff;
  for (const auto& grid : cg::requested_grids(scene.cg, scene.dem)) {
    if (grid.du[2] != 0 || grid.dv[2] != 0 || grid.du[1] != 0 || grid.dv[0] != 0) continue;
    const double z = grid.origin[2];
    const compare::DepthNodes nodes = compare::kernel_depth_nodes(z, omega, cutoff, 0.0, box.height);
    const compare::UniformGrid uniform{grid.origin[0], grid.origin[1], grid.du[0], grid.dv[1], grid.nu, grid.nv};
    const auto smoothed = kernel_averaged_stress(solver, grid, nodes, {0, 0, 1}, z, uniform, z, omega, cutoff,
                                                 "depth node z =", rank);
    if (rank == 0) fem::write_stress_csv((dir / ("smoothed_" + grid.name + ".csv")).string(), grid.points(), smoothed);
  }

  // The same on each side wall (side_xlo ...): planes parallel to the wall at
  // distances into the box (wall_normal_nodes), the kernel cut at the wall
  // (nothing outside the box) and, in the wall's own grid, at the base.
  for (const auto& grid : cg::requested_grids(scene.cg, scene.dem)) {
    const bool x_wall = grid.du[0] == 0 && grid.dv[0] == 0, y_wall = grid.du[1] == 0 && grid.dv[1] == 0;
    // Only the walls themselves (slice_y0 is vertical too, but inside the box).
    if (grid.name.rfind("side_", 0) != 0 || !(x_wall || y_wall) || grid.dv[2] == 0 || grid.du[2] != 0) continue;
    const int normal = x_wall ? 0 : 1, along = x_wall ? 1 : 0;
    fem::Vec3 inward{0, 0, 0};
    inward[static_cast<std::size_t>(normal)] = grid.origin[static_cast<std::size_t>(normal)] < 0 ? 1.0 : -1.0;
    const double width = 2 * std::abs(grid.origin[static_cast<std::size_t>(normal)]);
    const compare::DepthNodes nodes = compare::wall_normal_nodes(omega, cutoff, width);
    const compare::UniformGrid uniform{grid.origin[static_cast<std::size_t>(along)], grid.origin[2],
                                       grid.du[static_cast<std::size_t>(along)], grid.dv[2], grid.nu, grid.nv};
    const auto smoothed = kernel_averaged_stress(solver, grid, nodes, inward, 0.0, uniform, 0.0, omega, cutoff,
                                                 "wall distance", rank);
    if (rank == 0) fem::write_stress_csv((dir / ("smoothed_" + grid.name + ".csv")).string(), grid.points(), smoothed);
  }

  const auto traction = solver.base_traction();
  if (rank == 0) fem::write_base_traction_csv((dir / "base_traction.csv").string(), traction);
  const double sampling_seconds = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  if (scene.output.vtk) solver.write_vtu(dir.string(), "solution");
  const double output_seconds = seconds_since(t0);

  if (rank == 0) {
    fem::SummaryInfo info;
    info.scene_hash = scene_hash_text(scene_hash(scene));
    info.material = scene.fem.material == fem::Material::isotropic ? "isotropic"
                    : scene.fem.material == fem::Material::cubic   ? "cubic" : "lattice";
    info.constants = {problem.stiffness[0][0], problem.stiffness[0][1], problem.stiffness[3][3]};
    if (scene.fem.material == fem::Material::lattice) info.lattice = fem::lattice_network(scene.dem);
    info.degree = problem.degree;
    info.mesh = scene.fem.mesh == fem::MeshSource::gmsh ? "gmsh" : "dealii";
    info.box = box;
    info.load_force = problem.load_force;
    info.load_radius = problem.load_radius;
    for (unsigned id = fem::BoundaryId::base; id <= fem::BoundaryId::top; ++id)
      info.faces[id] = face_name(problem.faces[id]);
    info.warnings = warnings;
    info.sampling_seconds = sampling_seconds;
    info.output_seconds = output_seconds;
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
