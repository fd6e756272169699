// ParaView output of the solution: DIR/<name>.pvtu + one .vtu per rank with
// the displacement (vector), the compression-positive stress as a 3 x 3
// tensor ("stress", nine components in VTK's row-major order xx xy xz yx yy
// yz zx zy zz, which ParaView shows as a tensor) and the von Mises stress.
// This file's job is writing those files.
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/data_postprocessor.h>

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
  explicit StressPostprocessor(const SymmetricTensor<4, dim>& C) : C_(C) {}

  void evaluate_vector_field(const DataPostprocessorInputs::Vector<dim>& in,
                             std::vector<Vector<double>>& out) const override {
    for (std::size_t q = 0; q < in.solution_gradients.size(); ++q) {
      Tensor<2, dim> grad_u;
      for (int c = 0; c < dim; ++c) grad_u[c] = in.solution_gradients[q][c];
      const SymmetricTensor<2, dim> s = -stress_from_gradient(C_, grad_u);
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
  UpdateFlags get_needed_update_flags() const override { return update_gradients; }

 private:
  SymmetricTensor<4, dim> C_;
};

}  // namespace

std::string ElasticBox::write_vtu(const std::string& directory, const std::string& name) const {
  const Impl& s = *impl_;
  DataOut<dim> data_out;
  data_out.attach_dof_handler(s.dof_handler);
  const std::vector<DataComponentInterpretation::DataComponentInterpretation> vector_field(
      dim, DataComponentInterpretation::component_is_part_of_vector);
  data_out.add_data_vector(s.ghosted_solution, std::vector<std::string>(dim, "displacement"),
                           DataOut<dim>::type_dof_data, vector_field);
  const StressPostprocessor stress(s.stiffness);
  data_out.add_data_vector(s.ghosted_solution, stress);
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
