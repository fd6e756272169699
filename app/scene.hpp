#pragma once
// A scene: every setting of a paired DEM/FEM study, typed. Produced by
// parse_scene_* (the only code that reads the scene format) and consumed by
// the subcommands, which hand each module its own config.
#include <string>
#include <string_view>
#include <vector>

#include "compare/config.hpp"
#include "dem/cg/config.hpp"
#include "dem/config.hpp"
#include "fem/config.hpp"

namespace cvd::app {

struct OutputConfig {
  bool vtk = true;           // ParaView files (.vtp/.pvd, .vti, .vtu)
  bool contact_network = true;  // contact lines in the DEM VTK output
};

struct Scene {
  std::string source;  // file the scene came from ("<builtin:demo>" for the demo)
  std::string name = "scene";
  dem::DemConfig dem;
  cg::CgConfig cg;
  fem::FemConfig fem;
  compare::CompareConfig compare;
  OutputConfig output;
  std::vector<std::string> warnings;  // accepted but worth saying (nu near 0.5, ...)
};

// Parse and validate. Throws SceneError (app/errors.hpp) naming the file,
// the line and the key on any bad input.
Scene parse_scene_file(const std::string& path);
Scene parse_scene_string(std::string_view text, const std::string& source_name);

// Every setting actually used, as TOML that parses back to the same Scene.
std::string resolved_scene_toml(const Scene& scene);

}  // namespace cvd::app
