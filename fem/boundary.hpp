#pragma once
// Boundary ids of the box, shared by meshes/box.geo (physical surface tags),
// the deal.II-generated fallback mesh and the solver, which chooses each
// face's condition by its id (MFEM-style attributes).
#include <array>

namespace cvd::fem {

enum BoundaryId : unsigned {
  base = 1,  // z = 0
  xlo = 2,   // x = -Lx/2
  xhi = 3,   // x = +Lx/2
  ylo = 4,   // y = -Ly/2
  yhi = 5,   // y = +Ly/2
  top = 6,   // z = H: free except the load
};
inline constexpr std::array<BoundaryId, 5> support_boundaries = {base, xlo, xhi, ylo, yhi};
inline constexpr std::array<const char*, 7> boundary_names = {"", "base", "xlo", "xhi",
                                                              "ylo", "yhi", "top"};

// What a face of the box does.
enum class FaceCondition {
  free,        // traction-free (or loaded, on the top)
  bonded,      // u = 0
  sliding,     // u . n = 0, no shear traction
  prescribed,  // u = a given field (verification problems)
};

}  // namespace cvd::fem
