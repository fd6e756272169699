// ParaView output of the solution: DIR/<name>.pvtu + one .vtu per rank with
// the displacement (vector), the compression-positive stress as a 3 x 3
// tensor ("stress", nine components in VTK's row-major order xx xy xz yx yy
// yz zx zy zz, which ParaView shows as a tensor) and the von Mises stress.
// This file's job is writing those files.
#include <deal.II/lac/trilinos_parallel_block_vector.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/data_postprocessor.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "fem/elastic_box_impl.hpp"

namespace cvd::fem {

using namespace dealii;

namespace {

// Stress from the displacement gradient at the output points: the
// compression-positive tensor s (nine components, row-major) and von Mises
// sqrt(3/2 dev(s):dev(s)) (sign free).
class StressPostprocessor : public DataPostprocessor<dim> {
 public:
  // C: the strain stiffness; with_pressure: the mixed formulation's p is
  // component dim of the solution, and sigma = C : eps - p I.
  StressPostprocessor(const SymmetricTensor<4, dim>& C, bool with_pressure)
      : C_(C), with_pressure_(with_pressure) {}

  void evaluate_vector_field(const DataPostprocessorInputs::Vector<dim>& in,
                             std::vector<Vector<double>>& out) const override {
    for (std::size_t q = 0; q < in.solution_gradients.size(); ++q) {
      Tensor<2, dim> grad_u;
      for (int c = 0; c < dim; ++c) grad_u[c] = in.solution_gradients[q][c];
      const double p = with_pressure_ ? in.solution_values[q](dim) : 0.0;
      const SymmetricTensor<2, dim> s = -stress_from_gradient(C_, grad_u, p);
      for (unsigned i = 0; i < dim; ++i)
        for (unsigned j = 0; j < dim; ++j) out[q](dim * i + j) = s[i][j];
      const SymmetricTensor<2, dim> dev = deviator(s);
      out[q](dim * dim) = std::sqrt(1.5 * scalar_product(dev, dev));
    }
  }
  std::vector<std::string> get_names() const override {
    std::vector<std::string> names(dim * dim, "stress");
    names.push_back("von_mises");
    return names;
  }
  std::vector<DataComponentInterpretation::DataComponentInterpretation>
  get_data_component_interpretation() const override {
    std::vector<DataComponentInterpretation::DataComponentInterpretation> kinds(
        dim * dim, DataComponentInterpretation::component_is_part_of_tensor);
    kinds.push_back(DataComponentInterpretation::component_is_scalar);
    return kinds;
  }
  UpdateFlags get_needed_update_flags() const override { return update_values | update_gradients; }

 private:
  SymmetricTensor<4, dim> C_;
  bool with_pressure_;
};

}  // namespace

std::string ElasticBox::write_vtu(const std::string& directory, const std::string& name) const {
  const Impl& s = *impl_;
  DataOut<dim> data_out;
  data_out.attach_dof_handler(s.dof_handler);
  std::vector<DataComponentInterpretation::DataComponentInterpretation> kinds(
      dim, DataComponentInterpretation::component_is_part_of_vector);
  std::vector<std::string> names(dim, "displacement");
  if (s.mixed) {
    kinds.push_back(DataComponentInterpretation::component_is_scalar);
    names.push_back("pressure");  // p = -K div u, positive in compression
  }
  // Mixed: the solution as a block vector (displacement, pressure), each
  // block's owned DoFs one range per rank; deal.II 9.4's DataOut deadlocks
  // on two ranks when handed the monolithic vector, whose owned DoFs are two
  // ranges per rank.
  TrilinosWrappers::MPI::BlockVector blocks;
  if (s.mixed) {
    TrilinosWrappers::MPI::BlockVector owned(s.owned_blocks, s.comm);
    const auto nu = static_cast<std::ptrdiff_t>(owned.block(0).locally_owned_size());
    std::copy(s.solution.begin(), s.solution.begin() + nu, owned.block(0).begin());
    std::copy(s.solution.begin() + nu, s.solution.end(), owned.block(1).begin());
    blocks.reinit(s.owned_blocks, s.relevant_blocks, s.comm);
    blocks = owned;
  }
  const StressPostprocessor stress(s.strain_stiffness, s.mixed);
  if (s.mixed) {
    data_out.add_data_vector(blocks, names, DataOut<dim>::type_dof_data, kinds);
    data_out.add_data_vector(blocks, stress);
  } else {
    data_out.add_data_vector(s.ghosted_solution, names, DataOut<dim>::type_dof_data, kinds);
    data_out.add_data_vector(s.ghosted_solution, stress);
  }
  Vector<float> subdomain(s.triangulation.n_active_cells());
  for (auto& v : subdomain) v = static_cast<float>(s.triangulation.locally_owned_subdomain());
  data_out.add_data_vector(subdomain, "rank");
  data_out.build_patches(s.mapping, s.problem.degree);
  // <name>.pvtu names one piece per rank, <name>_<rank>.vtu.
  const unsigned rank = Utilities::MPI::this_mpi_process(s.comm);
  const auto piece = [&](unsigned r) { return name + "_" + std::to_string(r) + ".vtu"; };
  {
    std::ofstream out(directory + "/" + piece(rank));
    data_out.write_vtu(out);
    if (!out) throw SolverFailure("cannot write " + directory + "/" + piece(rank));
  }
  if (rank == 0) {
    std::vector<std::string> pieces;
    for (unsigned r = 0; r < Utilities::MPI::n_mpi_processes(s.comm); ++r) pieces.push_back(piece(r));
    std::ofstream out(directory + "/" + name + ".pvtu");
    data_out.write_pvtu_record(out, pieces);
    if (!out) throw SolverFailure("cannot write " + directory + "/" + name + ".pvtu");
  }
  return name + ".pvtu";
}

}  // namespace cvd::fem
