#pragma once
// Linear elasticity of the box (docs/model.md §7) with deal.II: a distributed
// (p4est) hexahedral mesh, Q1 or Q2 elements, CG + ML AMG with the six
// rigid-body modes or a direct solver; or the mixed u-p formulation
// (Taylor-Hood Q2-Q1, block-preconditioned GMRES, fem/mixed_solver.cpp);
// the reaction forces, and stresses at arbitrary points. deal.II stays
// behind this header (pimpl), so the command line and the tests compile
// without it.
//
// Sign convention: internally the usual tension-positive mechanics
// (sigma = C : eps, traction t = sigma n); every stress this class returns
// is flipped to the toolkit's compression-positive convention. Reactions are
// the forces the supports exert on the solid: with a downward load their
// vertical sum is +F_app.
#include <array>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/vec3.hpp"
#include "fem/boundary.hpp"
#include "fem/config.hpp"
#include "fem/formulation.hpp"
#include "fem/materials.hpp"
#include "fem/part_times.hpp"

namespace cvd::fem {

using VectorField = std::function<Vec3(const Vec3&)>;
// Compression-positive stress at a point: xx, yy, zz, xy, xz, yz (the CSV order).
using Stress6 = std::array<double, 6>;

// The box: base centred on x = y = 0 at z = 0, top at z = height.
struct BoxSize {
  double lx = 10, ly = 10, height = 10;
};

struct MeshOptions {
  MeshSource source = MeshSource::dealii;
  std::string msh_file;           // gmsh: the hexahedral .msh (physical groups = BoundaryId)
  double element_size = 1.0;      // deal.II generator: size far from the load axis [d]
  double load_element_size = 0.25;  // and near it
  double vertical_element_size = 0;  // cap through the height; 0 = element_size
  double fine_zone_radius = 0.75;   // half-width of the uniform fine zone around the axis [d]
  int global_refinements = 0;
  int load_refinements = 0;       // extra refinements of the cells under the load disc
  int adaptive_cycles = 0;        // Kelly-estimated refine-and-solve cycles
};

struct SolverOptions {
  Solver kind = Solver::automatic;  // automatic: direct up to direct_dof_limit DOFs
  double tolerance = 1e-10;         // relative residual ||K u - f|| / ||f||
  int max_iterations = 10000;
  long direct_dof_limit = 8000;  // KLU fill grows fast in 3D
};

// Everything that defines one elastic solve; independent of the scene format.
struct ElasticProblem {
  BoxSize box;
  Voigt stiffness{};                // tension-positive, Voigt (materials.hpp)
  int degree = 1;                   // of the displacement formulation
  // displacement: u in Q_degree. mixed: Taylor-Hood Q2-Q1 in (u, p), p the
  // pressure -K div u (fem/formulation.hpp; degree is then 2). automatic:
  // resolved_formulation of the stiffness.
  Formulation formulation = Formulation::displacement;
  // Condition of each face, indexed by BoundaryId (index 0 unused).
  std::array<FaceCondition, 7> faces{FaceCondition::free, FaceCondition::bonded,
                                     FaceCondition::bonded, FaceCondition::bonded,
                                     FaceCondition::bonded, FaceCondition::bonded,
                                     FaceCondition::free};
  VectorField prescribed_displacement;  // used by FaceCondition::prescribed faces
  // The load: uniform downward traction on the top disc r < load_radius with
  // total force load_force (the traction is scaled by the disc area as the
  // quadrature sees it, so the applied total is exactly load_force).
  double load_force = 1.0, load_radius = 0.5;
  // When set, replaces the disc: the traction vector t = sigma n (tension
  // positive) on the whole top face (verification problems).
  VectorField top_traction;
  MeshOptions mesh;
  SolverOptions solver;
};

struct CycleReport {
  long cells = 0, dofs = 0;
  int iterations = 0;           // 0 for the direct solver
  // solve_with_stiffness: the AMG of an earlier stiffness served as the
  // preconditioner (false: built for this matrix, or a direct solve).
  bool preconditioner_reused = false;
  double residual = 0;          // relative, recomputed after the solve
  double setup_seconds = 0, assemble_seconds = 0, solve_seconds = 0;
};

struct SolveReport {
  std::vector<CycleReport> cycles;  // the last one is the answer
  std::string solver;               // "cg-amg", "gmres-block" (mixed) or "direct"
  std::string formulation;          // "displacement" or "mixed"
  std::string elements;             // "Q1", "Q2" or "Q2-Q1"
  int ranks = 1;
  double mesh_seconds = 0, total_seconds = 0;
  // mesh, setup, assemble, solve (summed over the cycles), refine, reactions.
  PartTimes parts;
  double load_area = 0;             // disc area as integrated
  Vec3 applied_load{};              // total applied force (tension-positive axes)
  // Reaction forces of the supports on the solid, per BoundaryId (a DOF on
  // an edge counts for the first face in support_boundaries order).
  std::array<Vec3, 7> reaction{};
  Vec3 total_reaction{};
};

// One base node of the consistent reaction: the nodal force over the
// integral of its shape function on the base (its tributary area).
struct BaseTraction {
  double x = 0, y = 0;
  double force_z = 0;   // vertical reaction force at the node [mg], + = pushes the solid up
  double area = 0;      // integral of the nodal shape function over the base [d^2]
  double t_z() const { return force_z / area; }  // compression positive
};

// A structured planar grid (the CG grids of dem/cg/grid.hpp):
// node (i, j) = origin + i du + j dv, 0 <= i < nu, 0 <= j < nv, stored at i + nu j.
struct PlanarGrid {
  Vec3 origin{}, du{}, dv{};
  int nu = 1, nv = 1;
};

// Stress (compression positive) and displacement at every grid node.
struct GridSample {
  std::vector<Stress6> stress;
  std::vector<Vec3> displacement;
};

class SolverFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ElasticBox {
 public:
  // progress: called on rank 0 with a one-line message per stage (may be empty).
  explicit ElasticBox(ElasticProblem problem,
                      std::function<void(const std::string&)> progress = {});
  ~ElasticBox();
  ElasticBox(const ElasticBox&) = delete;
  ElasticBox& operator=(const ElasticBox&) = delete;

  // Mesh, then setup -> assemble -> solve (-> estimate -> refine) per cycle.
  // Throws SolverFailure when the linear solver does not converge.
  void run();

  // After run(): the same problem with another stiffness (of the same
  // formulation, which stays as run() resolved it) on the same mesh, DoFs,
  // constraints and sparsity pattern: reassemble, solve, reactions. The
  // report's last cycle is replaced by this solve's. CG + AMG reuses the AMG
  // of the last matrix it was built for as the preconditioner, capped at
  // reuse_iteration_factor times the iterations that fresh AMG took; past
  // the cap the AMG is rebuilt for this matrix and the solve repeated
  // (reuse_iteration_factor <= 0: always rebuilt). For a sequence of nearby
  // materials (a fit) this saves the AMG setup. Throws SolverFailure as run().
  void solve_with_stiffness(const Voigt& stiffness, double reuse_iteration_factor = 3.0);

  const SolveReport& report() const;

  // Collective: every rank passes its own points (possibly none) and gets
  // the values at them. Stresses are averaged over the cells that share a
  // point (partition independent). Throws SolverFailure if a point lies
  // outside the box.
  std::vector<Stress6> stress_at(const std::vector<Vec3>& points) const;
  std::vector<Vec3> displacement_at(const std::vector<Vec3>& points) const;

  // Collective; complete on rank 0, empty elsewhere. The same averaging as
  // stress_at, but cell-driven: each locally owned cell finds the grid nodes
  // inside it by the grid's arithmetic, so a million-point plane costs a
  // pass over the cells instead of a million point searches. Throws
  // SolverFailure (on every rank) if a node lies in no cell.
  GridSample sample_grid(const PlanarGrid& grid) const;

  // Collective; the base nodes sorted by (y, x), complete on rank 0, empty elsewhere.
  std::vector<BaseTraction> base_traction() const;

  // Collective: DIR/<name>.pvtu and one .vtu per rank with the displacement,
  // the compression-positive stress tensor and the von Mises stress.
  // Returns the .pvtu file name.
  std::string write_vtu(const std::string& directory, const std::string& name) const;

  int rank() const;
  int ranks() const;

  struct Impl;  // the deal.II state (fem/elastic_box_impl.hpp), opaque here

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace cvd::fem
