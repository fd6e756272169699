#pragma once
// Internal: the deal.II state of ElasticBox, shared by its translation units
// (elastic_box.cpp: the algorithm; mesh.cpp: the triangulation;
// solution_vtu.cpp: ParaView output). Not for use outside fem/.
#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/mapping_q1.h>
#include <deal.II/lac/affine_constraints.h>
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
  dealii::FESystem<dim> fe;
  dealii::DoFHandler<dim> dof_handler;
  dealii::MappingQ1<dim> mapping;
  dealii::SymmetricTensor<4, dim> stiffness;

  dealii::IndexSet locally_owned, locally_relevant;
  dealii::AffineConstraints<double> hanging_constraints;  // hanging nodes only
  dealii::AffineConstraints<double> constraints;          // hanging nodes + supports
  dealii::TrilinosWrappers::SparseMatrix system_matrix;
  dealii::TrilinosWrappers::MPI::Vector system_rhs;
  dealii::TrilinosWrappers::MPI::Vector solution;          // owned
  dealii::TrilinosWrappers::MPI::Vector ghosted_solution;  // locally relevant
  dealii::TrilinosWrappers::MPI::Vector residual;          // K u - f, ghosted after compute
  dealii::TrilinosWrappers::MPI::Vector base_shape_integral;  // int_base phi_i dA

  SolveReport report;

  void say(const std::string& message) const;
  void build_mesh();  // mesh.cpp
  void refine_under_load(int times);
  void setup_system();
  void make_constraints();
  void assemble_system();
  void solve();
  void compute_reactions();
  void refine_adaptively();
};

// Tension-positive stress from the displacement gradient: sigma = C : sym(grad u).
dealii::SymmetricTensor<2, dim> stress_from_gradient(const dealii::SymmetricTensor<4, dim>& C,
                                                     const dealii::Tensor<2, dim>& grad_u);

}  // namespace cvd::fem
