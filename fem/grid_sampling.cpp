// Sampling the solution on the structured CG grids (ElasticBox::sample_grid).
//
// Cell-driven: for each locally owned cell, the grid nodes that can lie in
// it follow from projecting its bounding box onto the grid axes; each
// candidate is mapped to the reference cell, kept if inside (to 1e-10), and
// evaluated with FEPointEvaluation. Sums and counts are reduced to rank 0 and
// averaged, so a node on a face or an edge gets the mean of the cells around
// it, independent of the partition. Stresses flip to compression positive.
#include <deal.II/base/mpi.h>
#include <deal.II/fe/mapping.h>
#include <deal.II/matrix_free/fe_point_evaluation.h>

#include <cmath>

#include "fem/elastic_box_impl.hpp"

namespace cvd::fem {

using namespace dealii;

namespace {

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Grid coordinates (a, b) of a point x: least squares on x - o = a du + b dv.
std::array<double, 2> grid_coordinates(const PlanarGrid& g, const Vec3& x) {
  const Vec3 r{x[0] - g.origin[0], x[1] - g.origin[1], x[2] - g.origin[2]};
  const double uu = dot(g.du, g.du), uv = dot(g.du, g.dv), vv = dot(g.dv, g.dv);
  const double ru = dot(r, g.du), rv = dot(r, g.dv), det = uu * vv - uv * uv;
  return {(ru * vv - rv * uv) / det, (rv * uu - ru * uv) / det};
}

}  // namespace

// Long: one pass over the cells: finding the grid nodes in a cell and evaluating the solution there share the cell's bounds and point evaluator.
GridSample ElasticBox::sample_grid(const PlanarGrid& g) const {
  const Impl& s = *impl_;
  const std::size_t n = static_cast<std::size_t>(g.nu) * static_cast<std::size_t>(g.nv);
  // Per node: 6 stress + 3 displacement sums and a count.
  std::vector<double> sums(10 * n, 0.0);

  const Vec3 normal{g.du[1] * g.dv[2] - g.du[2] * g.dv[1], g.du[2] * g.dv[0] - g.du[0] * g.dv[2],
                    g.du[0] * g.dv[1] - g.du[1] * g.dv[0]};
  const double plane = dot(normal, g.origin);
  FEPointEvaluation<dim, dim> evaluator(s.mapping, s.fe, update_values | update_gradients);
  // The mixed formulation's pressure, component dim (unused otherwise).
  FEPointEvaluation<1, dim> pressure(s.mapping, s.fe, update_values, s.mixed ? dim : 0);
  std::vector<double> local_values(s.fe.n_dofs_per_cell());
  std::vector<Point<dim>> unit_points;
  std::vector<std::size_t> node_of;

  for (const auto& cell : s.dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    const auto box = cell->bounding_box();
    const double tol = 1e-10 * cell->diameter();
    const Point<dim> lo = box.get_boundary_points().first, hi = box.get_boundary_points().second;
    // Does the plane cross the box at all?
    double pmin = 1e300, pmax = -1e300, amin = 1e300, amax = -1e300, bmin = 1e300, bmax = -1e300;
    for (int c = 0; c < 8; ++c) {
      const Vec3 x{(c & 1) ? hi[0] : lo[0], (c & 2) ? hi[1] : lo[1], (c & 4) ? hi[2] : lo[2]};
      const double p = dot(normal, x);
      pmin = std::min(pmin, p);
      pmax = std::max(pmax, p);
      const auto ab = grid_coordinates(g, x);
      amin = std::min(amin, ab[0]);
      amax = std::max(amax, ab[0]);
      bmin = std::min(bmin, ab[1]);
      bmax = std::max(bmax, ab[1]);
    }
    const double ntol = tol * std::sqrt(dot(normal, normal));
    if (plane < pmin - ntol || plane > pmax + ntol) continue;
    const int i0 = std::max(0, static_cast<int>(std::ceil(amin - 1e-9)));
    const int i1 = std::min(g.nu - 1, static_cast<int>(std::floor(amax + 1e-9)));
    const int j0 = std::max(0, static_cast<int>(std::ceil(bmin - 1e-9)));
    const int j1 = std::min(g.nv - 1, static_cast<int>(std::floor(bmax + 1e-9)));
    unit_points.clear();
    node_of.clear();
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const Point<dim> x(g.origin[0] + i * g.du[0] + j * g.dv[0], g.origin[1] + i * g.du[1] + j * g.dv[1],
                           g.origin[2] + i * g.du[2] + j * g.dv[2]);
        bool in_box = true;
        for (int c = 0; c < dim; ++c) in_box = in_box && x[c] >= lo[c] - tol && x[c] <= hi[c] + tol;
        if (!in_box) continue;
        Point<dim> unit;
        try {
          unit = s.mapping.transform_real_to_unit_cell(cell, x);
        } catch (const Mapping<dim>::ExcTransformationFailed&) {
          continue;
        }
        if (!GeometryInfo<dim>::is_inside_unit_cell(unit, 1e-10)) continue;
        unit_points.push_back(unit);
        node_of.push_back(static_cast<std::size_t>(i) + static_cast<std::size_t>(g.nu) * j);
      }
    if (unit_points.empty()) continue;
    cell->get_dof_values(s.ghosted_solution, local_values.begin(), local_values.end());
    evaluator.reinit(cell, unit_points);
    evaluator.evaluate(local_values, EvaluationFlags::values | EvaluationFlags::gradients);
    if (s.mixed) {
      pressure.reinit(cell, unit_points);
      pressure.evaluate(local_values, EvaluationFlags::values);
    }
    for (std::size_t q = 0; q < unit_points.size(); ++q) {
      const auto grad = evaluator.get_gradient(q);
      const auto value = evaluator.get_value(q);
      Tensor<2, dim> grad_u;
      for (int c = 0; c < dim; ++c)
        for (int d = 0; d < dim; ++d) grad_u[c][d] = grad[c][d];
      const SymmetricTensor<2, dim> sigma =
          stress_from_gradient(s.strain_stiffness, grad_u, s.mixed ? pressure.get_value(q) : 0.0);
      double* out = &sums[10 * node_of[q]];
      const double st[6] = {-sigma[0][0], -sigma[1][1], -sigma[2][2], -sigma[0][1], -sigma[0][2], -sigma[1][2]};
      for (int c = 0; c < 6; ++c) out[c] += st[c];
      for (int c = 0; c < dim; ++c) out[6 + c] += value[c];
      out[9] += 1;
    }
  }

  std::vector<double> total(Utilities::MPI::this_mpi_process(s.comm) == 0 ? sums.size() : 0);
  MPI_Reduce(sums.data(), total.data(), static_cast<int>(sums.size()), MPI_DOUBLE, MPI_SUM, 0, s.comm);
  GridSample out;
  int missing = 0;
  if (Utilities::MPI::this_mpi_process(s.comm) == 0) {
    out.stress.resize(n);
    out.displacement.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const double* t = &total[10 * k];
      if (!(t[9] > 0)) {
        ++missing;
        continue;
      }
      for (int c = 0; c < 6; ++c) out.stress[k][c] = t[c] / t[9];
      for (int c = 0; c < dim; ++c) out.displacement[k][c] = t[6 + c] / t[9];
    }
  }
  MPI_Bcast(&missing, 1, MPI_INT, 0, s.comm);
  if (missing > 0)
    throw SolverFailure(std::to_string(missing) + " grid node(s) lie outside the FEM box");
  return out;
}

}  // namespace cvd::fem
