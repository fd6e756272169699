// The mixed displacement-pressure system (docs/fem.md, "Mixed formulation"):
// Taylor-Hood Q2-Q1, the pressure p = -K div u as its own field, solved by
// GMRES with a block-triangular preconditioner as in deal.II step-22,
// step-55 and step-56. The rest of the solver (mesh, constraints, load,
// reactions, sampling) is elastic_box.cpp's, for both formulations.
#include <deal.II/base/timer.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/lac/block_sparsity_pattern.h>
#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/solver_gmres.h>
#include <deal.II/lac/sparsity_tools.h>

#include <algorithm>
#include <sstream>

#include "fem/elastic_box_impl.hpp"

namespace cvd::fem {

using namespace dealii;

// ---------------------------------------------------------------------------
// The cell matrix of the perturbed Lagrangian (docs/fem.md, "Mixed
// formulation"): with the split C = C_dev + K I (x) I and p = -K div u,
//   (C_dev eps(u), eps(v)) - (p, div v) = (t, v)_top        for all v,
//   -(div u, q) - (p, q) / K            = 0                 for all q,
// a symmetric indefinite system whose entries stay bounded as K -> infinity
// (incompressibility is the limit 1/K = 0). Each shape function is either a
// displacement component or the pressure; only the pairs that couple are
// integrated.
void mixed_cell_matrix(const ElasticBox::Impl& s, const FEValues<dim>& fe_values, FullMatrix<double>& matrix,
                       FullMatrix<double>* preconditioner) {
  const FEValuesExtractors::Vector displacement(0);
  const FEValuesExtractors::Scalar pressure(dim);
  const unsigned n = s.fe.n_dofs_per_cell();
  const double inverse_bulk = 1.0 / s.bulk;
  std::vector<bool> is_pressure(n);
  for (unsigned i = 0; i < n; ++i) is_pressure[i] = s.fe.system_to_component_index(i).first == dim;
  std::vector<SymmetricTensor<2, dim>> eps(n), c_eps(n);
  std::vector<double> div(n), phi(n);
  matrix = 0;
  if (preconditioner) *preconditioner = 0;
  for (unsigned q = 0; q < fe_values.n_quadrature_points; ++q) {
    const double JxW = fe_values.JxW(q);
    for (unsigned i = 0; i < n; ++i) {
      if (is_pressure[i]) {
        phi[i] = fe_values[pressure].value(i, q);
      } else {
        eps[i] = fe_values[displacement].symmetric_gradient(i, q);
        c_eps[i] = s.strain_stiffness * eps[i];
        div[i] = trace(eps[i]);
      }
    }
    for (unsigned i = 0; i < n; ++i)
      for (unsigned j = 0; j <= i; ++j) {
        double a = 0, m = 0;
        if (!is_pressure[i] && !is_pressure[j]) {
          a = c_eps[i] * eps[j];
          m = a;
        } else if (is_pressure[i] && is_pressure[j]) {
          a = -phi[i] * phi[j] * inverse_bulk;
          m = phi[i] * phi[j];
        } else {
          a = is_pressure[i] ? -phi[i] * div[j] : -div[i] * phi[j];
        }
        matrix(i, j) += a * JxW;
        if (preconditioner) (*preconditioner)(i, j) += m * JxW;
      }
  }
  for (unsigned i = 0; i < n; ++i)
    for (unsigned j = i + 1; j < n; ++j) {
      matrix(i, j) = matrix(j, i);
      if (preconditioner) (*preconditioner)(i, j) = (*preconditioner)(j, i);
    }
}

// ---------------------------------------------------------------------------
// The blocks: displacement DoFs [0, n_u), pressure [n_u, n) after the
// component-wise numbering of setup_system. The preconditioner matrix holds
// the displacement block A of the system (the same C_dev stiffness) and the
// pressure mass matrix M_p, and nothing between them (step-55).
void ElasticBox::Impl::setup_mixed_preconditioner() {
  const std::vector<unsigned> blocks{0, 0, 0, 1};
  const auto per_block = DoFTools::count_dofs_per_fe_block(dof_handler, blocks);
  n_displacement_dofs = per_block[0];
  const auto n = dof_handler.n_dofs();
  owned_blocks = {locally_owned.get_view(0, n_displacement_dofs), locally_owned.get_view(n_displacement_dofs, n)};
  relevant_blocks = {locally_relevant.get_view(0, n_displacement_dofs),
                     locally_relevant.get_view(n_displacement_dofs, n)};
  Table<2, DoFTools::Coupling> coupling(dim + 1, dim + 1);
  for (unsigned c = 0; c <= dim; ++c)
    for (unsigned d = 0; d <= dim; ++d)
      coupling[c][d] = (c < dim) == (d < dim) ? DoFTools::always : DoFTools::none;
  BlockDynamicSparsityPattern dsp(relevant_blocks);
  DoFTools::make_sparsity_pattern(dof_handler, coupling, dsp, constraints, false);
  SparsityTools::distribute_sparsity_pattern(dsp, locally_owned, comm, locally_relevant);
  preconditioner_matrix.clear();
  preconditioner_matrix.reinit(owned_blocks, dsp, comm);
}

namespace {

using Vector = TrilinosWrappers::MPI::Vector;

// A rank's entries of a monolithic vector are its displacement DoFs, then
// its pressure DoFs, in index order (a Trilinos map of a sorted IndexSet).
void split(const Vector& whole, Vector& u, Vector& p) {
  const auto nu = static_cast<std::ptrdiff_t>(u.locally_owned_size());
  std::copy(whole.begin(), whole.begin() + nu, u.begin());
  std::copy(whole.begin() + nu, whole.end(), p.begin());
}
void join(const Vector& u, const Vector& p, Vector& whole) {
  std::copy(u.begin(), u.end(), whole.begin());
  std::copy(p.begin(), p.end(), whole.begin() + static_cast<std::ptrdiff_t>(u.locally_owned_size()));
}

// The inverse of the pressure mass matrix by CG with Jacobi, to a relative
// 1e-6: inexact, hence the flexible outer GMRES.
class MassInverse {
 public:
  explicit MassInverse(const TrilinosWrappers::SparseMatrix& mass) : mass_(mass) { jacobi_.initialize(mass); }
  void vmult(Vector& dst, const Vector& src) const {
    SolverControl control(1000, 1e-6 * src.l2_norm());
    SolverCG<Vector> cg(control);
    dst = 0;
    cg.solve(mass_, dst, src, jacobi_);
  }

 private:
  const TrilinosWrappers::SparseMatrix& mass_;
  TrilinosWrappers::PreconditionJacobi jacobi_;
};

// Upper block-triangular preconditioner (step-22's "possible extensions",
// step-56): for the system [A B^T; B -M/K] and its Schur complement
// S = -(B A^-1 B^T + M_p / K) ~ -(1/(2G) + 1/K) M_p,
//   P^-1 [r_u; r_p]:  z_p = S^-1 r_p,  z_u = A^-1 (r_u - B^T z_p),
// with one AMG V-cycle for A^-1 and the scaled mass inverse for S^-1. B^T z_p
// is the displacement part of the system matrix times [0; z_p]. With exact
// blocks, GMRES would converge in two iterations.
class BlockTriangularPreconditioner {
 public:
  BlockTriangularPreconditioner(const ElasticBox::Impl& s, const TrilinosWrappers::PreconditionAMG& amg,
                                const MassInverse& mass_inverse, double schur_scale)
      : s_(s), amg_(amg), mass_inverse_(mass_inverse), schur_scale_(schur_scale),
        r_u_(s.owned_blocks[0], s.comm), r_p_(s.owned_blocks[1], s.comm),
        z_u_(s.owned_blocks[0], s.comm), z_p_(s.owned_blocks[1], s.comm),
        zero_u_(s.owned_blocks[0], s.comm), whole_(s.locally_owned, s.comm), product_(s.locally_owned, s.comm) {}

  void vmult(Vector& dst, const Vector& src) const {
    split(src, r_u_, r_p_);
    mass_inverse_.vmult(z_p_, r_p_);
    z_p_ *= -1.0 / schur_scale_;
    join(zero_u_, z_p_, whole_);
    s_.system_matrix.vmult(product_, whole_);
    split(product_, z_u_, r_p_);  // z_u = B^T z_p (r_p is free again)
    r_u_ -= z_u_;
    amg_.vmult(z_u_, r_u_);
    join(z_u_, z_p_, dst);
  }

 private:
  const ElasticBox::Impl& s_;
  const TrilinosWrappers::PreconditionAMG& amg_;
  const MassInverse& mass_inverse_;
  double schur_scale_;
  mutable Vector r_u_, r_p_, z_u_, z_p_, zero_u_, whole_, product_;
};

}  // namespace

// FGMRES (right preconditioned, so the criterion is the true residual
// ||K x - f|| / ||f||, as for CG) from x = 0.
int ElasticBox::Impl::solve_mixed_iterative(double rhs_norm) {
  std::vector<double> modes = rigid_body_modes(*this, owned_blocks[0]);
  TrilinosWrappers::PreconditionAMG amg;
  initialize_elasticity_amg(amg, preconditioner_matrix.block(0, 0), modes, true);
  const MassInverse mass_inverse(preconditioner_matrix.block(1, 1));
  const double schur_scale = 1 / (2 * shear) + 1 / bulk;
  const BlockTriangularPreconditioner preconditioner(*this, amg, mass_inverse, schur_scale);

  SolverControl control(problem.solver.max_iterations, problem.solver.tolerance * rhs_norm);
  SolverFGMRES<Vector> gmres(control, SolverFGMRES<Vector>::AdditionalData(50));
  solution = 0;
  try {
    gmres.solve(system_matrix, solution, system_rhs, preconditioner);
  } catch (const SolverControl::NoConvergence& e) {
    std::ostringstream msg;
    msg << "GMRES with the block preconditioner (mixed formulation) did not converge: residual "
        << e.last_residual / rhs_norm << " (relative) after " << e.last_step << " iterations, tolerance "
        << problem.solver.tolerance << "; raise fem.max_iterations or use fem.solver = \"direct\"";
    throw SolverFailure(msg.str());
  }
  return static_cast<int>(control.last_step());
}

}  // namespace cvd::fem
