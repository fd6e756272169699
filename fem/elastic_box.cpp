// The elastic box solver, organised like deal.II step-8/step-18/step-40:
// run() reads as the algorithm; each stage below says why it is done so.
#include <deal.II/base/index_set.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/mpi_remote_point_evaluation.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/timer.h>
#include <deal.II/distributed/grid_refinement.h>
#include <deal.II/dofs/dof_renumbering.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_solver.h>
#include <deal.II/numerics/error_estimator.h>
#include <deal.II/numerics/vector_tools.h>
#include <deal.II/numerics/vector_tools_evaluate.h>

#include <Teuchos_ParameterList.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "fem/elastic_box_impl.hpp"

namespace cvd::fem {

using namespace dealii;

namespace {

// A VectorField (plain arrays) as a deal.II Function, for boundary values:
// the displacement components of an element with n_components (a mixed
// element's pressure component, never constrained, reads 0).
class FieldFunction : public Function<dim> {
 public:
  FieldFunction(VectorField f, unsigned components) : Function<dim>(components), field_(std::move(f)) {}
  double value(const Point<dim>& p, const unsigned int component) const override {
    return component < dim ? field_({p[0], p[1], p[2]})[component] : 0.0;
  }
  void vector_value(const Point<dim>& p, Vector<double>& values) const override {
    const Vec3 u = field_({p[0], p[1], p[2]});
    values = 0;
    for (int c = 0; c < dim; ++c) values[c] = u[c];
  }

 private:
  VectorField field_;
};

SymmetricTensor<4, dim> tensor_of(const Voigt& v) {
  const Tensor4 full = tensor_from_voigt(v);
  SymmetricTensor<4, dim> C;
  for (int i = 0; i < dim; ++i)
    for (int j = i; j < dim; ++j)
      for (int k = 0; k < dim; ++k)
        for (int l = k; l < dim; ++l) C[i][j][k][l] = full[i][j][k][l];
  return C;
}

// Component normal to a support face: the one a sliding wall holds at zero.
unsigned normal_component(unsigned id) {
  return id == BoundaryId::base || id == BoundaryId::top ? 2
         : id == BoundaryId::xlo || id == BoundaryId::xhi ? 0 : 1;
}

Stress6 compression_positive(const SymmetricTensor<2, dim>& s) {
  return {-s[0][0], -s[1][1], -s[2][2], -s[0][1], -s[0][2], -s[1][2]};
}

}  // namespace

SymmetricTensor<2, dim> stress_from_gradient(const SymmetricTensor<4, dim>& C,
                                             const Tensor<2, dim>& grad_u, double pressure) {
  return C * symmetrize(grad_u) - pressure * unit_symmetric_tensor<dim>();
}

namespace {

// The formulation resolved (automatic -> displacement or mixed); the mixed
// one is Taylor-Hood Q2-Q1 whatever degree the displacement one would use.
ElasticProblem resolved(ElasticProblem p) {
  p.formulation = resolved_formulation(p.formulation, p.stiffness);
  if (p.formulation == Formulation::mixed) p.degree = 2;
  return p;
}

FESystem<dim> element_of(const ElasticProblem& p) {
  if (p.formulation == Formulation::mixed) return FESystem<dim>(FE_Q<dim>(2), dim, FE_Q<dim>(1), 1);
  return FESystem<dim>(FE_Q<dim>(p.degree), dim);
}

}  // namespace

ElasticBox::Impl::Impl(ElasticProblem p, std::function<void(const std::string&)> progress_fn)
    : problem(resolved(std::move(p))),
      progress(std::move(progress_fn)),
      comm(MPI_COMM_WORLD),
      triangulation(comm, Triangulation<dim>::limit_level_difference_at_vertices),
      mixed(problem.formulation == Formulation::mixed),
      fe(element_of(problem)),
      dof_handler(triangulation),
      stiffness(tensor_of(problem.stiffness)),
      strain_stiffness(mixed ? tensor_of(deviatoric_stiffness(problem.stiffness)) : stiffness),
      bulk(bulk_modulus(problem.stiffness)),
      shear(mean_shear_modulus(problem.stiffness)) {
  report.ranks = static_cast<int>(Utilities::MPI::n_mpi_processes(comm));
  report.formulation = formulation_name(problem.formulation);
  report.elements = mixed ? "Q2-Q1" : "Q" + std::to_string(problem.degree);
}

void ElasticBox::Impl::say(const std::string& message) const {
  if (progress && Utilities::MPI::this_mpi_process(comm) == 0) progress(message);
}

// ---------------------------------------------------------------------------
// Local refinement: the cells touching the top face under the load disc,
// where the traction jumps and the stress is largest.
void ElasticBox::Impl::refine_under_load(int times) {
  const double H = problem.box.height;
  for (int t = 0; t < times; ++t) {
    for (const auto& cell : triangulation.active_cell_iterators()) {
      if (!cell->is_locally_owned()) continue;
      const Point<dim> c = cell->center();
      const double r = std::hypot(c[0], c[1]);
      if (H - c[2] < cell->diameter() && r < problem.load_radius + cell->diameter())
        cell->set_refine_flag();
    }
    triangulation.execute_coarsening_and_refinement();
  }
}

// ---------------------------------------------------------------------------
// DoFs, constraints and the distributed sparsity pattern (step-40).
void ElasticBox::Impl::setup_system() {
  dof_handler.distribute_dofs(fe);
  // Mixed: displacement DoFs first, then pressure (the blocks of the
  // preconditioner); within the displacement block a node's three
  // components stay together, as ML's "PDE equations" wants.
  if (mixed) DoFRenumbering::component_wise(dof_handler, std::vector<unsigned>{0, 0, 0, 1});
  locally_owned = dof_handler.locally_owned_dofs();
  DoFTools::extract_locally_relevant_dofs(dof_handler, locally_relevant);
  make_constraints();

  DynamicSparsityPattern dsp(locally_relevant);
  DoFTools::make_sparsity_pattern(dof_handler, dsp, constraints, false);
  SparsityTools::distribute_sparsity_pattern(dsp, locally_owned, comm, locally_relevant);
  system_matrix.reinit(locally_owned, locally_owned, dsp, comm);
  system_rhs.reinit(locally_owned, comm);
  solution.reinit(locally_owned, comm);
  ghosted_solution.reinit(locally_owned, locally_relevant, comm);
  if (mixed) setup_mixed_preconditioner();
}

// Each face's condition comes from its boundary id: bonded (u = 0), sliding
// (normal component zero; the tangential traction vanishes naturally),
// prescribed (a given field) or free (natural: traction or zero). Only the
// displacement components are constrained: the mixed formulation's pressure
// has no boundary condition.
void ElasticBox::Impl::make_constraints() {
  hanging_constraints.clear();
  hanging_constraints.reinit(locally_relevant);
  DoFTools::make_hanging_node_constraints(dof_handler, hanging_constraints);
  hanging_constraints.close();

  constraints.clear();
  constraints.reinit(locally_relevant);
  DoFTools::make_hanging_node_constraints(dof_handler, constraints);
  const Functions::ZeroFunction<dim> zero(fe.n_components());
  const ComponentMask displacement = fe.component_mask(FEValuesExtractors::Vector(0));
  for (unsigned id = BoundaryId::base; id <= BoundaryId::top; ++id) {
    switch (problem.faces[id]) {
      case FaceCondition::free: break;
      case FaceCondition::bonded:
        VectorTools::interpolate_boundary_values(mapping, dof_handler, id, zero, constraints, displacement);
        break;
      case FaceCondition::sliding:
        VectorTools::interpolate_boundary_values(
            mapping, dof_handler, id, zero, constraints,
            fe.component_mask(FEValuesExtractors::Scalar(normal_component(id))));
        break;
      case FaceCondition::prescribed: {
        if (!problem.prescribed_displacement)
          throw SolverFailure("a prescribed face needs prescribed_displacement");
        const FieldFunction field(problem.prescribed_displacement, fe.n_components());
        VectorTools::interpolate_boundary_values(mapping, dof_handler, id, field, constraints, displacement);
        break;
      }
    }
  }
  constraints.close();
}

// ---------------------------------------------------------------------------
// The cell stiffness and load, shared by the assembly and the reactions.
//
// Every shape function of FESystem(FE_Q, 3) has one nonzero component c_i,
// so eps(phi_i) : C : eps(phi_j) = g_i,p C_{c_i p c_j q} g_j,q with g the
// scalar shape gradient: 27 + 3 multiplications per pair and point instead
// of the full tensor contraction.
namespace {

struct CellScratch {
  CellScratch(const Mapping<dim>& mapping, const FiniteElement<dim>& fe, int degree)
      : fe_values(mapping, fe, QGauss<dim>(degree + 1), update_values | update_gradients | update_JxW_values),
        load_face(mapping, fe, QIterated<dim - 1>(QGauss<1>(degree + 1), 6),
                  update_values | update_quadrature_points | update_JxW_values),
        base_face(mapping, fe, QGauss<dim - 1>(degree + 1), update_values | update_JxW_values),
        matrix(fe.n_dofs_per_cell(), fe.n_dofs_per_cell()),
        preconditioner(fe.n_dofs_per_cell(), fe.n_dofs_per_cell()),
        rhs(fe.n_dofs_per_cell()),
        dofs(fe.n_dofs_per_cell()) {}
  FEValues<dim> fe_values;
  FEFaceValues<dim> load_face, base_face;
  FullMatrix<double> matrix, preconditioner;  // the latter mixed only
  Vector<double> rhs;
  std::vector<types::global_dof_index> dofs;
};

}  // namespace

struct LoadOnTop {
  // Disc: t = (0, 0, -pressure) where r < radius. Field: t = top_traction(x).
  double pressure = 0;
};

static void cell_matrix(const ElasticBox::Impl& s, CellScratch& w, bool with_preconditioner = false) {
  if (s.mixed) {
    mixed_cell_matrix(s, w.fe_values, w.matrix, with_preconditioner ? &w.preconditioner : nullptr);
    return;
  }
  const auto& fe = s.fe;
  const unsigned n = fe.n_dofs_per_cell();
  double C[dim][dim][dim][dim];
  for (int i = 0; i < dim; ++i)
    for (int j = 0; j < dim; ++j)
      for (int k = 0; k < dim; ++k)
        for (int l = 0; l < dim; ++l) C[i][j][k][l] = s.stiffness[i][j][k][l];
  std::vector<unsigned> comp(n);
  for (unsigned i = 0; i < n; ++i) comp[i] = fe.system_to_component_index(i).first;
  std::vector<Tensor<1, dim>> g(n);
  w.matrix = 0;
  for (unsigned q = 0; q < w.fe_values.n_quadrature_points; ++q) {
    const double JxW = w.fe_values.JxW(q);
    for (unsigned i = 0; i < n; ++i) g[i] = w.fe_values.shape_grad_component(i, q, comp[i]);
    for (unsigned i = 0; i < n; ++i) {
      double h[dim][dim] = {};  // h[d][q'] = g_i,p C[c_i][p][d][q']
      for (int p = 0; p < dim; ++p)
        for (int d = 0; d < dim; ++d)
          for (int r = 0; r < dim; ++r) h[d][r] += g[i][p] * C[comp[i]][p][d][r];
      for (unsigned j = 0; j <= i; ++j) {
        const double* hd = h[comp[j]];
        w.matrix(i, j) += (hd[0] * g[j][0] + hd[1] * g[j][1] + hd[2] * g[j][2]) * JxW;
      }
    }
  }
  for (unsigned i = 0; i < n; ++i)
    for (unsigned j = i + 1; j < n; ++j) w.matrix(i, j) = w.matrix(j, i);
}

// Load vector of one cell from its top faces. Returns the applied force and,
// for the disc, the area where the traction acts (before scaling).
static void cell_load(const ElasticBox::Impl& s, CellScratch& w,
                      const DoFHandler<dim>::active_cell_iterator& cell, double pressure,
                      Vec3& force, double& disc_area) {
  w.rhs = 0;
  if (s.problem.faces[BoundaryId::top] != FaceCondition::free) return;
  const auto& P = s.problem;
  for (const auto f : cell->face_indices()) {
    if (!cell->face(f)->at_boundary() || cell->face(f)->boundary_id() != BoundaryId::top) continue;
    // A disc load touches only faces near the axis.
    const Point<dim> fc = cell->face(f)->center();
    if (!P.top_traction && std::hypot(fc[0], fc[1]) > P.load_radius + cell->face(f)->diameter())
      continue;
    w.load_face.reinit(cell, f);
    for (unsigned q = 0; q < w.load_face.n_quadrature_points; ++q) {
      const Point<dim>& x = w.load_face.quadrature_point(q);
      Vec3 t{};
      if (P.top_traction) {
        t = P.top_traction({x[0], x[1], x[2]});
      } else if (std::hypot(x[0], x[1]) < P.load_radius) {
        t = {0, 0, -pressure};
        disc_area += w.load_face.JxW(q);
      }
      for (int c = 0; c < dim; ++c) force[c] += t[c] * w.load_face.JxW(q);
      for (unsigned i = 0; i < s.fe.n_dofs_per_cell(); ++i) {
        const unsigned c = s.fe.system_to_component_index(i).first;
        if (c >= dim) continue;  // the pressure equation has no load
        w.rhs(i) += w.load_face.shape_value(i, q) * t[c] * w.load_face.JxW(q);
      }
    }
  }
}

// The disc load's pressure: F over the disc area as the load quadrature
// sees it, so that the applied total is exactly F on any mesh.
static double disc_pressure(ElasticBox::Impl& s, CellScratch& w) {
  if (s.problem.top_traction) return 0;
  double area = 0;
  Vec3 ignored{};
  for (const auto& cell : s.dof_handler.active_cell_iterators())
    if (cell->is_locally_owned()) cell_load(s, w, cell, 0.0, ignored, area);
  area = Utilities::MPI::sum(area, s.comm);
  if (!(area > 0))
    throw SolverFailure("the load disc covers no quadrature point of the top face; refine the mesh");
  s.report.load_area = area;
  return s.problem.load_force / area;
}

void ElasticBox::Impl::assemble_system() {
  CellScratch w(mapping, fe, problem.degree);
  const double pressure = disc_pressure(*this, w);
  Vec3 force{};
  double area = 0;
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    w.fe_values.reinit(cell);
    cell_matrix(*this, w, mixed);
    cell_load(*this, w, cell, pressure, force, area);
    cell->get_dof_indices(w.dofs);
    constraints.distribute_local_to_global(w.matrix, w.rhs, w.dofs, system_matrix, system_rhs);
    if (mixed) constraints.distribute_local_to_global(w.preconditioner, w.dofs, preconditioner_matrix);
  }
  system_matrix.compress(VectorOperation::add);
  system_rhs.compress(VectorOperation::add);
  if (mixed) preconditioner_matrix.compress(VectorOperation::add);
  for (int c = 0; c < dim; ++c) report.applied_load[c] = Utilities::MPI::sum(force[c], comm);
}

// ---------------------------------------------------------------------------
// The near null space of elasticity for ML: on each displacement DoF among
// `rows`, the three translations and the three rotations u = e_a x (x - 0).
std::vector<double> rigid_body_modes(const ElasticBox::Impl& s, const IndexSet& rows) {
  const std::size_t n_rows = rows.n_elements();
  std::vector<double> modes(6 * n_rows, 0.0);
  FEValues<dim> support(s.mapping, s.fe, Quadrature<dim>(s.fe.get_unit_support_points()),
                        update_quadrature_points);
  std::vector<types::global_dof_index> dofs(s.fe.n_dofs_per_cell());
  for (const auto& cell : s.dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    support.reinit(cell);
    cell->get_dof_indices(dofs);
    for (unsigned i = 0; i < dofs.size(); ++i) {
      const unsigned c = s.fe.system_to_component_index(i).first;
      if (c >= dim || !rows.is_element(dofs[i])) continue;
      const std::size_t row = rows.index_within_set(dofs[i]);
      const Point<dim>& x = support.quadrature_point(i);
      auto mode = [&](int m) -> double& { return modes[m * n_rows + row]; };
      mode(static_cast<int>(c)) = 1.0;  // translation along c
      // rotations about x, y, z: (0,-z,y), (z,0,-x), (-y,x,0)
      const double rot[3][3] = {{0, -x[2], x[1]}, {x[2], 0, -x[0]}, {-x[1], x[0], 0}};
      for (int a = 0; a < 3; ++a) mode(3 + a) = rot[a][c];
    }
  }
  return modes;
}

void initialize_elasticity_amg(TrilinosWrappers::PreconditionAMG& amg,
                               const TrilinosWrappers::SparseMatrix& matrix, std::vector<double>& modes,
                               bool higher_order) {
  TrilinosWrappers::PreconditionAMG::AdditionalData data;
  data.elliptic = true;
  data.higher_order_elements = higher_order;
  data.smoother_sweeps = 2;
  data.aggregation_threshold = 0.02;
  Teuchos::ParameterList ml;
  std::unique_ptr<Epetra_MultiVector> unused_modes;
  data.set_parameters(ml, unused_modes, matrix);
  ml.set("null space: type", "pre-computed");
  ml.set("null space: dimension", 6);
  ml.set("null space: vectors", modes.data());
  // FESystem numbering (also the mixed one's displacement block) keeps the
  // 3 components of a node together.
  if (matrix.trilinos_matrix().NumMyRows() % 3 == 0) ml.set("PDE equations", 3);
  amg.initialize(matrix, ml);
}

// ---------------------------------------------------------------------------
// CG + AMG. With a kept AMG (an earlier stiffness on the same mesh; see
// solve_with_stiffness) CG first tries it, capped at reuse_iteration_factor
// times the iterations it took fresh: the AMG's coarse levels are Galerkin
// products of the old matrix, a good preconditioner for a nearby one, and its
// setup is the dearer part of a solve. Past the cap (or when the old
// smoother's eigenvalue bounds no longer fit and CG stalls) the AMG is built
// for this matrix and the solve starts again.
int ElasticBox::Impl::solve_cg_amg(double rhs_norm) {
  CycleReport& cycle = report.cycles.back();
  cycle.preconditioner_reused = false;
  if (displacement_amg && reuse_iteration_factor > 0) {
    const int cap = std::max(10, static_cast<int>(std::ceil(reuse_iteration_factor * amg_fresh_iterations)));
    SolverControl control(std::min(cap, problem.solver.max_iterations), problem.solver.tolerance * rhs_norm);
    SolverCG<TrilinosWrappers::MPI::Vector> cg(control);
    TrilinosWrappers::MPI::Vector attempt(solution);
    try {
      cg.solve(system_matrix, attempt, system_rhs, *displacement_amg);
      solution = attempt;
      cycle.preconditioner_reused = true;
      return static_cast<int>(control.last_step());
    } catch (const SolverControl::NoConvergence&) {
      // fall through: a fresh AMG for this matrix
    }
  }
  std::vector<double> modes = rigid_body_modes(*this, locally_owned);
  displacement_amg = std::make_unique<TrilinosWrappers::PreconditionAMG>();
  initialize_elasticity_amg(*displacement_amg, system_matrix, modes, problem.degree > 1);
  SolverControl control(problem.solver.max_iterations, problem.solver.tolerance * rhs_norm);
  SolverCG<TrilinosWrappers::MPI::Vector> cg(control);
  try {
    cg.solve(system_matrix, solution, system_rhs, *displacement_amg);
  } catch (const SolverControl::NoConvergence& e) {
    std::ostringstream msg;
    msg << "CG + AMG did not converge: residual " << e.last_residual / rhs_norm
        << " (relative) after " << e.last_step << " iterations, tolerance "
        << problem.solver.tolerance << "; raise fem.max_iterations or use fem.solver = \"direct\"";
    throw SolverFailure(msg.str());
  }
  amg_fresh_iterations = static_cast<int>(control.last_step());
  return amg_fresh_iterations;
}

// ---------------------------------------------------------------------------
// Solve. Small problems: a sparse direct solver (Amesos KLU; it pivots, so
// the indefinite mixed system too). Otherwise, displacement formulation: CG
// with smoothed-aggregation AMG (Trilinos ML) given the six rigid-body modes
// as its near null space. Mixed: block-preconditioned GMRES
// (mixed_solver.cpp).
void ElasticBox::Impl::solve() {
  CycleReport& cycle = report.cycles.back();
  Timer timer;
  const bool direct = problem.solver.kind == Solver::direct ||
                      (problem.solver.kind == Solver::automatic &&
                       static_cast<long>(dof_handler.n_dofs()) <= problem.solver.direct_dof_limit);
  report.solver = direct ? "direct" : mixed ? "gmres-block" : "cg-amg";
  const double rhs_norm = system_rhs.l2_norm();
  if (direct) {
    SolverControl control(1, 0);
    TrilinosWrappers::SolverDirect solver(control);
    solver.solve(system_matrix, solution, system_rhs);
    cycle.iterations = 0;
  } else if (mixed) {
    cycle.iterations = solve_mixed_iterative(rhs_norm);
  } else {
    cycle.iterations = solve_cg_amg(rhs_norm);
  }
  // The residual of the constrained system, recomputed, for both solvers.
  TrilinosWrappers::MPI::Vector r(locally_owned, comm);
  system_matrix.vmult(r, solution);
  r -= system_rhs;
  cycle.residual = rhs_norm > 0 ? r.l2_norm() / rhs_norm : r.l2_norm();
  if (!(cycle.residual <= std::max(10 * problem.solver.tolerance, 1e-8))) {
    std::ostringstream msg;
    msg << "the " << report.solver << " solve left a relative residual of " << cycle.residual;
    throw SolverFailure(msg.str());
  }
  constraints.distribute(solution);
  ghosted_solution = solution;
  cycle.solve_seconds = timer.wall_time();
}

// ---------------------------------------------------------------------------
// Consistent reactions: r = K u - f assembled without the support
// constraints (hanging nodes still folded into their masters). At a
// supported DOF r is the force the support exerts on the solid; elsewhere it
// vanishes to solver precision. Partition of unity makes sum r_z = -sum f_z
// = F_app exactly, the balance the tests check.
void ElasticBox::Impl::compute_reactions() {
  CellScratch w(mapping, fe, problem.degree);
  const double pressure = report.load_area > 0 ? problem.load_force / report.load_area : 0.0;
  residual.reinit(locally_owned, comm);
  base_shape_integral.reinit(locally_owned, comm);
  Vector<double> u_local(fe.n_dofs_per_cell()), r_local(fe.n_dofs_per_cell()),
      a_local(fe.n_dofs_per_cell());
  Vec3 ignored{};
  double ignored_area = 0;
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    w.fe_values.reinit(cell);
    cell_matrix(*this, w);
    cell_load(*this, w, cell, pressure, ignored, ignored_area);
    cell->get_dof_values(ghosted_solution, u_local);
    w.matrix.vmult(r_local, u_local);
    r_local -= w.rhs;
    cell->get_dof_indices(w.dofs);
    hanging_constraints.distribute_local_to_global(r_local, w.dofs, residual);
    // Tributary areas of the base nodes: the integral of each z shape function.
    a_local = 0;
    for (const auto f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary() || cell->face(f)->boundary_id() != BoundaryId::base) continue;
      w.base_face.reinit(cell, f);
      for (unsigned q = 0; q < w.base_face.n_quadrature_points; ++q)
        for (unsigned i = 0; i < fe.n_dofs_per_cell(); ++i)
          if (fe.system_to_component_index(i).first == 2)
            a_local(i) += w.base_face.shape_value(i, q) * w.base_face.JxW(q);
    }
    hanging_constraints.distribute_local_to_global(a_local, w.dofs, base_shape_integral);
  }
  residual.compress(VectorOperation::add);
  base_shape_integral.compress(VectorOperation::add);

  // Attribute each owned DOF to the first support face that holds it.
  std::vector<IndexSet> component_dofs;
  for (unsigned c = 0; c < dim; ++c)
    component_dofs.push_back(
        DoFTools::extract_dofs(dof_handler, fe.component_mask(FEValuesExtractors::Scalar(c))));
  std::vector<char> counted(locally_owned.n_elements(), 0);
  std::array<Vec3, 7> local{};
  for (const unsigned id : support_boundaries) {
    const IndexSet on_face = DoFTools::extract_boundary_dofs(
        dof_handler, ComponentMask(), std::set<types::boundary_id>{types::boundary_id(id)});
    for (const auto g : on_face) {
      if (!locally_owned.is_element(g)) continue;
      const auto k = locally_owned.index_within_set(g);
      if (counted[k]) continue;
      counted[k] = 1;
      for (unsigned c = 0; c < dim; ++c)
        if (component_dofs[c].is_element(g)) local[id][c] += residual[g];
    }
  }
  Vec3 total{};
  for (const auto g : locally_owned)
    for (unsigned c = 0; c < dim; ++c)
      if (component_dofs[c].is_element(g)) total[c] += residual[g];
  for (unsigned id = 0; id < 7; ++id)
    for (unsigned c = 0; c < dim; ++c) report.reaction[id][c] = Utilities::MPI::sum(local[id][c], comm);
  for (unsigned c = 0; c < dim; ++c) report.total_reaction[c] = Utilities::MPI::sum(total[c], comm);
}

// Kelly's jump estimator on the displacement (not the pressure), 30 % of the cells refined.
void ElasticBox::Impl::refine_adaptively() {
  Vector<float> indicators(triangulation.n_active_cells());
  KellyErrorEstimator<dim>::estimate(mapping, dof_handler, QGauss<dim - 1>(problem.degree + 1),
                                     {}, ghosted_solution, indicators,
                                     fe.component_mask(FEValuesExtractors::Vector(0)), nullptr,
                                     numbers::invalid_unsigned_int,
                                     triangulation.locally_owned_subdomain());
  parallel::distributed::GridRefinement::refine_and_coarsen_fixed_number(triangulation, indicators,
                                                                         0.3, 0.0);
  triangulation.execute_coarsening_and_refinement();
}

// ---------------------------------------------------------------------------
// The public face.

ElasticBox::ElasticBox(ElasticProblem problem, std::function<void(const std::string&)> progress)
    : impl_(std::make_unique<Impl>(std::move(problem), std::move(progress))) {}

ElasticBox::~ElasticBox() = default;

void ElasticBox::run() {
  Impl& s = *impl_;
  Timer total;
  PartTimes& parts = s.report.parts;
  PartTimer part;
  s.build_mesh();
  s.refine_under_load(s.problem.mesh.load_refinements);
  parts.add("mesh", part.elapsed());
  s.report.mesh_seconds = parts.parts.back().second.wall;
  for (int cycle = 0; cycle <= s.problem.mesh.adaptive_cycles; ++cycle) {
    if (cycle > 0) {
      part.restart();
      s.refine_adaptively();
      parts.add("refine", part.elapsed());
    }
    s.report.cycles.emplace_back();
    CycleReport& r = s.report.cycles.back();
    part.restart();
    s.setup_system();
    PartSeconds setup = part.elapsed();
    r.setup_seconds = setup.wall;
    parts.add("setup", setup);
    r.cells = static_cast<long>(s.triangulation.n_global_active_cells());
    r.dofs = static_cast<long>(s.dof_handler.n_dofs());
    s.say("cycle " + std::to_string(cycle) + ": " + std::to_string(r.cells) + " cells, " +
          std::to_string(r.dofs) + " DOFs; assembling");
    part.restart();
    s.assemble_system();
    const PartSeconds assemble = part.elapsed();
    r.assemble_seconds = assemble.wall;
    parts.add("assemble", assemble);
    s.say("solving");
    part.restart();
    s.solve();
    parts.add("solve", part.elapsed());
    s.say("solved: " + s.report.solver + ", " + std::to_string(r.iterations) + " iterations");
  }
  part.restart();
  s.compute_reactions();
  parts.add("reactions", part.elapsed());
  s.report.total_seconds = total.wall_time();
}

// The material of a re-solve; the formulation stays (a mixed one needs
// C : I = 3K I, which deviatoric_stiffness checks).
void ElasticBox::Impl::set_stiffness(const Voigt& c) {
  problem.stiffness = c;
  stiffness = tensor_of(c);
  strain_stiffness = mixed ? tensor_of(deviatoric_stiffness(c)) : stiffness;
  bulk = bulk_modulus(c);
  shear = mean_shear_modulus(c);
}

void ElasticBox::solve_with_stiffness(const Voigt& stiffness, double reuse_iteration_factor) {
  Impl& s = *impl_;
  if (s.report.cycles.empty()) throw SolverFailure("solve_with_stiffness before run()");
  Timer total;
  PartTimes& parts = s.report.parts;
  PartTimer part;
  s.set_stiffness(stiffness);
  s.reuse_iteration_factor = reuse_iteration_factor;
  CycleReport& r = s.report.cycles.back();
  r = CycleReport{static_cast<long>(s.triangulation.n_global_active_cells()), static_cast<long>(s.dof_handler.n_dofs())};
  s.system_matrix = 0;
  s.system_rhs = 0;
  if (s.mixed) s.preconditioner_matrix = 0;
  s.assemble_system();
  const PartSeconds assemble = part.elapsed();
  r.assemble_seconds = assemble.wall;
  parts.add("assemble", assemble);
  part.restart();
  s.solve();
  parts.add("solve", part.elapsed());
  part.restart();
  s.compute_reactions();
  parts.add("reactions", part.elapsed());
  s.report.total_seconds = total.wall_time();
}

const SolveReport& ElasticBox::report() const { return impl_->report; }

int ElasticBox::rank() const { return static_cast<int>(Utilities::MPI::this_mpi_process(impl_->comm)); }
int ElasticBox::ranks() const { return impl_->report.ranks; }

namespace {
std::vector<Point<dim>> to_points(const std::vector<Vec3>& points) {
  std::vector<Point<dim>> out;
  out.reserve(points.size());
  for (const auto& p : points) out.emplace_back(p[0], p[1], p[2]);
  return out;
}
}  // namespace

// Point values through RemotePointEvaluation: each point is found in every
// cell (on any rank) that contains it, within a tolerance, and the results
// are averaged, so a point on a cell face gets the mean of its neighbours
// whichever way the mesh is partitioned.
std::vector<Stress6> ElasticBox::stress_at(const std::vector<Vec3>& points) const {
  const Impl& s = *impl_;
  Utilities::MPI::RemotePointEvaluation<dim> cache(1e-9);
  std::vector<Stress6> out(points.size());
  // The point evaluators take all of the element's components at once.
  auto stresses = [&](const auto& grads, const auto& values) {
    for (std::size_t k = 0; k < points.size(); ++k) {
      Tensor<2, dim> grad_u;
      for (int c = 0; c < dim; ++c)
        for (int d = 0; d < dim; ++d) grad_u[c][d] = grads[k][c][d];
      const double p = s.mixed ? values[k][dim] : 0.0;
      out[k] = compression_positive(stress_from_gradient(s.strain_stiffness, grad_u, p));
    }
  };
  // The first dim components are the displacement in both formulations
  // (deal.II 9.4 cannot reduce the gradients of a (dim+1)-component field).
  const auto grads = VectorTools::point_gradients<dim>(s.mapping, s.dof_handler, s.ghosted_solution,
                                                        to_points(points), cache);
  if (!cache.all_points_found()) throw SolverFailure("a sampling point lies outside the FEM box");
  if (s.mixed)
    stresses(grads, VectorTools::point_values<dim + 1>(s.mapping, s.dof_handler, s.ghosted_solution,
                                                       to_points(points), cache));
  else
    stresses(grads, std::vector<Tensor<1, dim + 1>>(points.size()));  // p = 0
  return out;
}

// The point location (which cell holds each point, on which rank) depends
// on the mesh and the points only: kept for a repeated point set, so the
// solves of a fit locate their points once.
std::vector<Vec3> ElasticBox::displacement_at(const std::vector<Vec3>& points) const {
  const Impl& s = *impl_;
  if (!s.point_cache || s.cached_points != points) {
    s.point_cache = std::make_unique<Utilities::MPI::RemotePointEvaluation<dim>>(1e-9);
    s.point_cache->reinit(to_points(points), s.triangulation, s.mapping);
    s.cached_points = points;
  }
  if (!s.point_cache->all_points_found()) throw SolverFailure("a sampling point lies outside the FEM box");
  std::vector<Vec3> out(points.size());
  const auto values = VectorTools::point_values<dim>(*s.point_cache, s.dof_handler, s.ghosted_solution);
  for (std::size_t k = 0; k < points.size(); ++k)
    for (int c = 0; c < dim; ++c) out[k][c] = values[k][c];  // the displacement components, 0..dim-1
  return out;
}

std::vector<BaseTraction> ElasticBox::base_traction() const {
  const Impl& s = *impl_;
  std::map<types::global_dof_index, Point<dim>> support;
  DoFTools::map_dofs_to_support_points(s.mapping, s.dof_handler, support);
  const IndexSet base_z = DoFTools::extract_boundary_dofs(
      s.dof_handler, s.fe.component_mask(FEValuesExtractors::Scalar(2)),
      std::set<types::boundary_id>{types::boundary_id(BoundaryId::base)});
  std::vector<double> local;  // x, y, force_z, area per node (packable for the gather)
  for (const auto g : base_z) {
    if (!s.locally_owned.is_element(g) || s.hanging_constraints.is_constrained(g)) continue;
    const double area = s.base_shape_integral[g];
    if (!(area > 0)) continue;
    const Point<dim>& x = support.at(g);
    local.insert(local.end(), {x[0], x[1], s.residual[g], area});
  }
  const auto gathered = Utilities::MPI::gather(s.comm, local, 0);
  std::vector<BaseTraction> all;
  for (const auto& part : gathered)
    for (std::size_t k = 0; k + 3 < part.size(); k += 4)
      all.push_back({part[k], part[k + 1], part[k + 2], part[k + 3]});
  std::sort(all.begin(), all.end(), [](const BaseTraction& a, const BaseTraction& b) {
    return a.y != b.y ? a.y < b.y : a.x < b.x;
  });
  return all;
}

}  // namespace cvd::fem
