#pragma once
// fem.accuracy applied to a FemConfig (docs/fem.md "Error model"): the
// element and the sizes of the measured mesh family (fem/accuracy.hpp) that
// meet the requested base-peak error with the fewest unknowns on this box.
#include "fem/config.hpp"

namespace cvd::fem {

// Candidates: Q2, and Q1 unless the formulation solved is the mixed one
// (always Taylor-Hood Q2-Q1, which uses Q2's model), each with the sizes
// sizes_for_accuracy gives for the box height. Of
// those whose predicted error meets `accuracy`, the one with the fewest
// unknowns (fem/mesh_count.hpp; Q2 on a tie); if none meets it, the one of
// the smallest predicted error. Sets config.degree, element_size,
// load_element_size, vertical_element_size and config.accuracy; the other
// settings (the load radius, whose fine zone the count includes) must
// already be final.
void choose_mesh_for_accuracy(FemConfig& config, double accuracy, double lx, double ly, double height,
                              Formulation solved);

}  // namespace cvd::fem
