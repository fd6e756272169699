#include "app/fem_gmsh.hpp"

#include <mpi.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "app/errors.hpp"
#include "box_geo.hpp"
#include "build_info.hpp"
#include "fem/gmsh_mesh.hpp"
#include "fem/grading.hpp"

namespace cvd::app {
namespace {

namespace fs = std::filesystem;

// $CVD_MESH_DIR/box.geo if set; otherwise the template embedded at build time
// (meshes/box.geo, fem/box_geo.hpp), written beside the mesh so that the run
// directory records the exact geometry gmsh meshed.
std::string box_geo(const std::string& msh) {
  if (const char* dir = std::getenv("CVD_MESH_DIR")) return std::string(dir) + "/box.geo";
  const std::string geo = (fs::path(msh).parent_path() / "box.geo").string();
  std::ofstream out(geo);
  out << fem::box_geo_template;
  if (!out.flush()) throw fem::GmshError("cannot write " + geo);
  return geo;
}

}  // namespace

void make_gmsh_mesh(const fem::ElasticProblem& problem, const std::string& msh, int rank) {
  std::string error;
  if (rank == 0) {
    fem::GmshBoxParameters g;
    g.lx = problem.box.lx;
    g.ly = problem.box.ly;
    g.height = problem.box.height;
    g.load_element_size = problem.mesh.load_element_size;
    g.element_size = problem.mesh.element_size;
    g.vertical_element_size = problem.mesh.vertical_element_size;
    g.fine_zone = problem.mesh.fine_zone_radius;
    g.grading = fem::grading_ratio;
    try {
      fem::run_gmsh_box(build::gmsh, box_geo(msh), g, msh);
    } catch (const fem::GmshError& e) {
      error = e.what();
    }
  }
  int failed = error.empty() ? 0 : 1;
  MPI_Bcast(&failed, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (failed) throw RunFailure(rank == 0 ? error : "gmsh failed on rank 0");
}

}  // namespace cvd::app
