#pragma once
// Running gmsh on meshes/box.geo (the I/O side of the FEM: the only place
// that starts the gmsh binary). The .geo is parameterised by -setnumber;
// its physical surfaces carry the BoundaryId numbers.
#include <stdexcept>
#include <string>

namespace cvd::fem {

struct GmshBoxParameters {
  double lx = 10, ly = 10, height = 10;
  double load_element_size = 0.25;  // h0 at the axis and under the top
  double element_size = 1.0;        // h1 far away
  double vertical_element_size = 0; // cap through the height; 0 = box.geo's Min(h1, H/12)
  double fine_zone = 0.75;          // half-width of the uniform fine zone
  double grading = 1.3;             // growth ratio from h0 to h1
};

class GmshError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Meshes `geo_file` into `msh_file` (MSH 2.2, hexahedra); the gmsh log goes
// to msh_file + ".log". Throws GmshError with the log's tail on failure.
void run_gmsh_box(const std::string& gmsh, const std::string& geo_file,
                  const GmshBoxParameters& p, const std::string& msh_file);

}  // namespace cvd::fem
