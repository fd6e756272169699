#include "fem/gmsh_mesh.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace cvd::fem {
namespace {

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string tail(const std::string& file, std::size_t max_chars) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string s = ss.str();
  return s.size() > max_chars ? s.substr(s.size() - max_chars) : s;
}

}  // namespace

void run_gmsh_box(const std::string& gmsh, const std::string& geo_file, const GmshBoxParameters& p,
                  const std::string& msh_file) {
  if (gmsh.empty()) throw GmshError("no gmsh executable configured (CVD_GMSH / GMSH_EXECUTABLE)");
  const std::string log = msh_file + ".log";
  const std::string cmd = fmt::format(
      "{} -3 -format msh22 -v 3 -setnumber Lx {:.17g} -setnumber Ly {:.17g} -setnumber H {:.17g} "
      "-setnumber h_load {:.17g} -setnumber h_far {:.17g} -setnumber fine_zone {:.17g} "
      "-setnumber grading {:.17g} -setnumber h_vertical {:.17g} {} -o {} > {} 2>&1",
      quoted(gmsh), p.lx, p.ly, p.height, p.load_element_size, p.element_size, p.fine_zone,
      p.grading, p.vertical_element_size, quoted(geo_file), quoted(msh_file), quoted(log));
  const int rc = std::system(cmd.c_str());
  std::ifstream check(msh_file);
  if (rc != 0 || !check)
    throw GmshError(fmt::format("gmsh failed on {} (exit {}); log {}:\n{}", geo_file, rc, log,
                                tail(log, 2000)));
}

}  // namespace cvd::fem
