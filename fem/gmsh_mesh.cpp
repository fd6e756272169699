#include "fem/gmsh_mesh.hpp"

#include <fmt/format.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "process/child_process.hpp"

namespace cvd::fem {
namespace {

std::string tail(const std::string& file, std::size_t max_chars) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string s = ss.str();
  return s.size() > max_chars ? s.substr(s.size() - max_chars) : s;
}

std::string number(double v) { return fmt::format("{:.17g}", v); }

}  // namespace

// gmsh runs as a child tied to cvd's life (process/child_process.hpp): a
// cvd killed while meshing takes gmsh with it.
void run_gmsh_box(const std::string& gmsh, const std::string& geo_file, const GmshBoxParameters& p,
                  const std::string& msh_file) {
  if (gmsh.empty()) throw GmshError("no gmsh executable configured (CVD_GMSH / GMSH_EXECUTABLE)");
  const std::string log = msh_file + ".log";
  const std::vector<std::string> argv = {
      gmsh, "-3", "-format", "msh22", "-v", "3",
      "-setnumber", "Lx", number(p.lx), "-setnumber", "Ly", number(p.ly), "-setnumber", "H", number(p.height),
      "-setnumber", "h_load", number(p.load_element_size), "-setnumber", "h_far", number(p.element_size),
      "-setnumber", "fine_zone", number(p.fine_zone), "-setnumber", "grading", number(p.grading),
      "-setnumber", "h_vertical", number(p.vertical_element_size), geo_file, "-o", msh_file};
  int status = 0;
  try {
    status = process::run_tied_child(argv, {SIGKILL, log});
  } catch (const std::runtime_error& e) {
    throw GmshError(fmt::format("gmsh on {}: {}", geo_file, e.what()));
  }
  std::ifstream check(msh_file);
  if (status != 0 || !check)
    throw GmshError(fmt::format("gmsh failed on {} ({}); log {}:\n{}", geo_file, process::describe_wait_status(status),
                                log, tail(log, 2000)));
}

}  // namespace cvd::fem
