#include "fem/accuracy_choice.hpp"

#include "fem/accuracy.hpp"
#include "fem/mesh_count.hpp"

namespace cvd::fem {

void choose_mesh_for_accuracy(FemConfig& config, double accuracy, double lx, double ly, double height,
                              Formulation solved) {
  const bool mixed = solved == Formulation::mixed;
  struct Candidate {
    int degree;
    AccuracySizes sizes;
    double unknowns;
  };
  auto candidate = [&](int degree) {
    FemConfig trial = config;
    const AccuracySizes a = sizes_for_accuracy(accuracy, base_peak_error_model(degree == 2), height);
    trial.element_size = a.element_size;
    trial.load_element_size = a.load_element_size;
    trial.vertical_element_size = a.vertical_element_size;
    const double n = box_mesh_unknowns(box_mesh_cells(trial, lx, ly, height), degree, mixed, config.global_refinements);
    return Candidate{degree, a, n};
  };
  Candidate best = candidate(2);
  if (!mixed) {
    const Candidate q1 = candidate(1);
    // Inside the range the prediction is the request itself, to round-off.
    auto meets = [&](const Candidate& c) { return c.sizes.predicted_error <= accuracy * (1 + 1e-9); };
    const bool q1_meets = meets(q1), q2_meets = meets(best);
    const bool q1_better = q1_meets ? !q2_meets || q1.unknowns < best.unknowns
                                    : !q2_meets && q1.sizes.predicted_error < best.sizes.predicted_error;
    if (q1_better) best = q1;
  }
  config.degree = best.degree;
  config.element_size = best.sizes.element_size;
  config.load_element_size = best.sizes.load_element_size;
  config.vertical_element_size = best.sizes.vertical_element_size;
  config.accuracy = {accuracy, best.sizes.predicted_error, best.sizes.scale, best.sizes.limited};
}

}  // namespace cvd::fem
