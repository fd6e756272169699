#pragma once
// Internal: the deal.II state of ElasticBox, shared by its translation units
// (elastic_box.cpp: the algorithm; mesh.cpp: the triangulation;
// solution_vtu.cpp: ParaView output; mixed_solver.cpp: the u-p system).
// Not for use outside fem/.
#include <deal.II/base/mpi_remote_point_evaluation.h>
#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/fe/mapping_q1.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/trilinos_block_sparse_matrix.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>

#include "fem/elastic_box.hpp"

namespace cvd::fem {

constexpr int dim = 3;

struct ElasticBox::Impl {
  explicit Impl(ElasticProblem p, std::function<void(const std::string&)> progress_fn);

  ElasticProblem problem;
  std::function<void(const std::string&)> progress;
  MPI_Comm comm;
  dealii::parallel::distributed::Triangulation<dim> triangulation;
  bool mixed;  // Taylor-Hood (u, p): components 0..2 displacement, 3 pressure
  dealii::FESystem<dim> fe;
  dealii::DoFHandler<dim> dof_handler;
  dealii::MappingQ1<dim> mapping;
  dealii::SymmetricTensor<4, dim> stiffness;         // C
  // What multiplies eps(u) in the stress: C, or C_dev in the mixed
  // formulation, where sigma = C_dev : eps(u) - p I (fem/formulation.hpp).
  dealii::SymmetricTensor<4, dim> strain_stiffness;
  double bulk = 0, shear = 0;  // K and the mean G (fem/formulation.hpp)

  dealii::IndexSet locally_owned, locally_relevant;
  dealii::AffineConstraints<double> hanging_constraints;  // hanging nodes only
  dealii::AffineConstraints<double> constraints;          // hanging nodes + supports
  dealii::TrilinosWrappers::SparseMatrix system_matrix;
  dealii::TrilinosWrappers::MPI::Vector system_rhs;
  dealii::TrilinosWrappers::MPI::Vector solution;          // owned
  dealii::TrilinosWrappers::MPI::Vector ghosted_solution;  // locally relevant
  dealii::TrilinosWrappers::MPI::Vector residual;          // K u - f, ghosted after compute
  dealii::TrilinosWrappers::MPI::Vector base_shape_integral;  // int_base phi_i dA

  // Mixed formulation: the DoFs are numbered displacement first, pressure
  // second (each rank owns one range of each); the blocks of the
  // preconditioner, diag(A, M_p), A the displacement block of the system and
  // M_p the pressure mass matrix.
  dealii::types::global_dof_index n_displacement_dofs = 0;
  std::vector<dealii::IndexSet> owned_blocks, relevant_blocks;
  dealii::TrilinosWrappers::BlockSparseMatrix preconditioner_matrix;

  SolveReport report;

  // The AMG of the displacement formulation's last fresh build, kept for
  // solve_with_stiffness, and the iterations CG took with it then.
  std::unique_ptr<dealii::TrilinosWrappers::PreconditionAMG> displacement_amg;
  int amg_fresh_iterations = 0;
  double reuse_iteration_factor = 0;  // 0: build the AMG for every matrix
  // The point location of displacement_at, kept while the points repeat.
  mutable std::unique_ptr<dealii::Utilities::MPI::RemotePointEvaluation<dim>> point_cache;
  mutable std::vector<Vec3> cached_points;

  void say(const std::string& message) const;
  void build_mesh();  // mesh.cpp
  void refine_under_load(int times);
  void setup_system();
  void make_constraints();
  void assemble_system();
  void solve();
  int solve_cg_amg(double rhs_norm);  // returns the iterations
  void set_stiffness(const Voigt& c);
  void setup_mixed_preconditioner();   // mixed_solver.cpp
  int solve_mixed_iterative(double rhs_norm);  // returns the iterations
  void compute_reactions();
  void refine_adaptively();
};

// Tension-positive stress from the displacement gradient and the pressure:
// sigma = C : sym(grad u) - p I, with C the strain_stiffness (p = 0 in the
// displacement formulation).
dealii::SymmetricTensor<2, dim> stress_from_gradient(const dealii::SymmetricTensor<4, dim>& C,
                                                     const dealii::Tensor<2, dim>& grad_u,
                                                     double pressure = 0);

// The mixed formulation's cell matrix (mixed_solver.cpp), into `matrix`:
//   [ (C_dev eps(v), eps(u))   -(div v, p) ]
//   [ -(q, div u)              -(q, p)/K   ]
// and, when `preconditioner` is given, diag((C_dev eps(v), eps(u)), (q, p)).
void mixed_cell_matrix(const ElasticBox::Impl& s, const dealii::FEValues<dim>& fe_values,
                       dealii::FullMatrix<double>& matrix, dealii::FullMatrix<double>* preconditioner);

// The six rigid-body modes (three translations, three rotations about the
// origin) on the displacement DoFs among `rows` (the locally owned DoFs or
// their displacement part), column-major in rows.n_elements(): the near null
// space given to ML.
std::vector<double> rigid_body_modes(const ElasticBox::Impl& s, const dealii::IndexSet& rows);

// Smoothed-aggregation AMG (ML) on an elasticity matrix, with the rigid-body
// modes as near null space (deal.II 9.4 only passes constant modes itself).
void initialize_elasticity_amg(dealii::TrilinosWrappers::PreconditionAMG& amg,
                               const dealii::TrilinosWrappers::SparseMatrix& matrix,
                               std::vector<double>& modes, bool higher_order);

}  // namespace cvd::fem
