// `cvd study STUDY [-o DIR]`: a sweep of one scene (design.md). Built for a
// force sweep: one run directory per applied force (DIR/force_<F>/, each a
// `cvd run` of the scene with load.force = F), then the linear regime of the
// fitted forces F_B/F_app (physics.md §8, compare/fit.hpp linear_regime) in
// DIR/study.json and a page DIR/study.html with F_B/F_app against F_app.
//
// The study file (TOML):
//   scene = "scenes/demo.toml"   # relative to the study file; "builtin:demo" for the demo
//   forces = [0.25, 0.5, 1, 2]   # applied forces [mg], > 0
//   tolerance = 0.05             # linear regime: F_B/F_app within a factor 1 + tolerance
//   route = "linear"             # optional: dem.route for every run (cheap responses)
//   fem = false                  # optional: also the FEM stages of every run (default false)
// Runs already in DIR are reused (run_pipeline's reuse, which also refuses a
// directory holding another scene).
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "app/command_registry.hpp"
#include "app/compare_stages.hpp"
#include "app/errors.hpp"
#include "app/toml_section.hpp"
#include "build_info.hpp"
#include "compare/run_dir_io.hpp"
#include "demo_scene.hpp"
#include "study_script.hpp"

namespace cvd::app {
namespace fs = std::filesystem;

namespace {

struct Study {
  Scene scene;
  std::vector<double> forces;
  double tolerance = 0.05;
  bool fem = false;
};

Study parse_study(const std::string& path) {
  if (!fs::is_regular_file(path)) throw UsageError(path + ": no such study file");
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw SceneError(path, static_cast<int>(e.source().begin.line), "", std::string(e.description()));
  }
  TomlSection top(path, &root, "", {"scene", "forces", "tolerance", "route", "fem"});
  top.reject_unknown_keys();
  Study s;
  if (!top.has("scene")) top.fail("scene", "missing: the scene file to sweep");
  const std::string scene = top.string("scene", "");
  if (scene == "builtin:demo") {
    s.scene = parse_scene_string(demo_scene_toml, "<builtin:demo>");
  } else {
    const fs::path p = fs::path(path).parent_path() / scene;
    if (!fs::is_regular_file(p)) top.fail("scene", fmt::format("'{}' is not a file", p.string()));
    s.scene = parse_scene_file(p.string());
  }
  s.forces = top.number_list("forces", Range::positive);
  if (s.forces.size() < 2) top.fail("forces", "a sweep needs at least two forces");
  std::sort(s.forces.begin(), s.forces.end());
  for (std::size_t k = 1; k < s.forces.size(); ++k)
    if (s.forces[k] == s.forces[k - 1]) top.fail("forces", fmt::format("force {} given twice", s.forces[k]));
  s.tolerance = top.number("tolerance", 0.05, Range::positive);
  if (top.has("route")) {
    const std::string r = top.choice("route", "dynamics", {"dynamics", "linear", "minimiser", "auto"});
    s.scene.dem.protocol.route = r == "dynamics" ? dem::Route::dynamics
                                 : r == "minimiser" ? dem::Route::minimiser
                                 : r == "linear" ? dem::Route::linear : dem::Route::automatic;
  }
  s.fem = top.boolean("fem", false);
  return s;
}

std::string force_dir_name(double f) { return fmt::format("force_{:g}", f); }

// The page: DIR/study.html from DIR/study.json (compare/study_report.py, embedded).
int run_study_page(const fs::path& dir) {
  const fs::path script = dir / ".study_report.py";
  {
    std::ofstream f(script);
    f << compare::study_script;
    if (!f) throw RunFailure("study: cannot write " + script.string());
  }
  const int rc = run_python(script.string(), dir.string(), (dir / "study.html").string());
  fs::remove(script);
  return rc;
}

bool registered = register_command(
    {"study", "A force sweep of one scene: one run per force, the linear regime, study.html", 6,
     [](CLI::App& sub) -> std::function<int()> {
       auto file = std::make_shared<std::string>();
       auto out = std::make_shared<std::string>();
       auto np = std::make_shared<int>(1);
       sub.add_option("study", *file, "Study file (TOML: scene, forces, tolerance, route, fem)")->required();
       sub.add_option("-o,--output", *out, "Study directory (default: study_<scene name>)");
       sub.add_option("--np", *np, "MPI ranks for the FEM stages (mpirun)")->check(CLI::PositiveNumber);
       return [file, out, np] {
         const Study study = parse_study(*file);
         for (const auto& w : study.scene.warnings) std::cerr << "warning: " << w << "\n";
         const fs::path dir = out->empty() ? "study_" + study.scene.name : *out;
         fs::create_directories(dir);
         std::vector<std::string> runs;
         for (double f : study.forces) {
           Scene s = study.scene;
           s.dem.load.force = f;
           s.fem.enabled = study.fem;
           s.compare.report = false;  // one page for the study, not one per run
           const std::string run_dir = (dir / force_dir_name(f)).string();
           fmt::print("study: F_app = {:g} -> {}\n", f, run_dir);
           std::cout.flush();
           run_pipeline(s, run_dir, {*np, false});
           runs.push_back(run_dir);
         }
         nlohmann::json summary = force_sweep_summary(runs, study.tolerance);
         summary["scene"] = study.scene.name;
         summary["study_file"] = *file;
         summary["route"] = nlohmann::json(study.scene.dem.protocol.route == dem::Route::dynamics ? "dynamics"
                                           : study.scene.dem.protocol.route == dem::Route::linear ? "linear"
                                           : study.scene.dem.protocol.route == dem::Route::minimiser ? "minimiser"
                                                                                                     : "auto");
         compare::write_text_atomically((dir / "study.json").string(), summary.dump(2) + "\n");
         const int rc = run_study_page(dir);
         if (rc != 0) throw RunFailure(fmt::format("study: the chart script failed (status {})", rc));
         fmt::print("{}\n", (dir / "study.html").string());
         return 0;
       };
     }});

}  // namespace
}  // namespace cvd::app
