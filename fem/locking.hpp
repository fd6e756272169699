#pragma once
// Where the displacement formulation meets a nearly incompressible solid
// (docs/fem.md "Accuracy", "Mixed formulation"): nu above 0.45 with
// fem.formulation = "displacement". Q1 locks there and Q2 loses accuracy.
// The scene parser warns of it once the degree is known; the material's own
// note of Q1 locking (stiffness_for) then says the same again, and the FEM
// stage keeps that note for fem/summary.json without printing it twice.
#include "fem/config.hpp"

namespace cvd::fem {

inline bool displacement_near_incompressible(const FemConfig& config) {
  return config.poisson_ratio > 0.45 && config.formulation == Formulation::displacement;
}

}  // namespace cvd::fem
