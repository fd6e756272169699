#pragma once
// A scene: every setting of a paired DEM/FEM study, typed. Produced by
// parse_scene_* (the only code that reads the scene format) and consumed by
// the subcommands, which hand each module its own config.
#include <cstdint>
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

// The [fem] keys whose values fem.accuracy chooses (the degree, the sizes)
// or would change under it (the refinements): a scene gives either these or
// the accuracy.
inline constexpr const char* fem_keys_chosen_by_accuracy[] = {
    "degree", "element_size", "load_element_size", "vertical_element_size",
    "global_refinements", "load_refinements", "adaptive_cycles"};

// Parse and validate. Throws SceneError (app/errors.hpp) naming the file,
// the line and the key on any bad input.
Scene parse_scene_file(const std::string& path);
Scene parse_scene_string(std::string_view text, const std::string& source_name);

// Every setting actually used, as TOML that parses back to the same Scene.
std::string resolved_scene_toml(const Scene& scene);

// A resolved scene's text without its leading comment lines (which name the
// file it came from): the same scene given by another path compares equal.
std::string scene_content(const std::string& resolved_toml);

// The scene's content hash (docs/run_directory.md): FNV-1a 64 of
// scene_content(resolved_scene_toml(scene)), box.vacancy_seed taken as 1
// when there are no vacancies. Every stage file records the
// hash of the scene it was made for, and every reader checks it; 0 is never
// a scene's hash (it means "not recorded").
std::uint64_t scene_hash(const Scene& scene);
// The hash as it is written in JSON files: 16 lower-case hex digits.
std::string scene_hash_text(std::uint64_t hash);

}  // namespace cvd::app
