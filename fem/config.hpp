#pragma once
// Typed settings of the finite-element stage (docs/model.md §7).
#include <string>

namespace cvd::fem {

enum class Material { isotropic, cubic, lattice };
enum class WallCondition { automatic, bonded, sliding };
enum class MeshSource { gmsh, dealii };
enum class Solver { automatic, cg_amg, direct };
// displacement: u alone (Q1 or Q2); mixed: Taylor-Hood Q2-Q1 in u and p
// (fem/formulation.hpp); automatic: mixed where the material is nearly
// incompressible.
enum class Formulation { automatic, displacement, mixed };

// What `fem.accuracy` chose (fem/accuracy.hpp, docs/fem.md "Error model"),
// filled in by the scene parser together with the degree and the sizes.
struct AccuracyChoice {
  double requested = 0;        // fem.accuracy (relative); 0: not asked, the sizes are the scene's
  double predicted_error = 0;  // the model's base-peak error at the chosen scale
  double scale = 0;            // s of the measured mesh family
  // The request lies outside what the model measured: below its floor (the
  // finest scale measured is used) or looser than its coarsest scale gives.
  bool limited = false;
};

struct FemConfig {
  bool enabled = true;
  Material material = Material::isotropic;
  double youngs_modulus = 1.0;  // E [mg/d^2]; only nu shapes the confined stress
  double poisson_ratio = 0.25;  // nu
  double c11 = 0, c12 = 0, c44 = 0;  // cubic constants [mg/d^2], box axes
  int degree = 1;               // Q1 or Q2 (the displacement formulation)
  Formulation formulation = Formulation::automatic;
  MeshSource mesh = MeshSource::gmsh;
  double element_size = 1.0;    // target size far from the load [d]
  double load_element_size = 0.25;  // near the load axis [d]
  double vertical_element_size = 0;  // largest thickness through the height [d]; 0 = min(element_size, H/12)
  int global_refinements = 0;
  int adaptive_cycles = 0;      // Kelly-based refinement cycles, 0 = off
  int load_refinements = 0;     // extra refinements of the cells under the load disc
  double load_radius = 0.5;     // traction disc radius [d]
  WallCondition base = WallCondition::automatic;   // automatic: bonded iff wall mu > 0
  WallCondition sides = WallCondition::automatic;
  Solver solver = Solver::automatic;
  double tolerance = 1e-10;     // relative residual
  int max_iterations = 10000;
  AccuracyChoice accuracy;      // requested > 0: degree and sizes above come from the error model
};

}  // namespace cvd::fem
