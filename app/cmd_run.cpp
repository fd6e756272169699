// `cvd run SCENE [-o DIR]`: the whole paired study of one scene. The stages
// run as the same binary's subcommands (`cvd dem`, `cvd cg`, `cvd fem`), so
// each stays the one implementation of its stage and the FEM may run under
// mpirun; a stage whose results are already in DIR is not run again.
#include <fmt/format.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "app/command_registry.hpp"
#include "app/compare_stages.hpp"
#include "app/errors.hpp"
#include "app/fem_box_scene.hpp"
#include "app/mpi_launch.hpp"
#include "app/run_directory.hpp"
#include "app/warnings.hpp"
#include "compare/run_dir_io.hpp"
#include "fem/linear_scaling.hpp"
#include "process/child_process.hpp"

namespace cvd::app {
namespace fs = std::filesystem;

namespace {

std::string self_path() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw RunFailure("cannot locate the cvd executable (/proc/self/exe)");
  return p.string();
}

// Runs argv without a shell, tied to cvd run's life (SIGTERM when it dies,
// which a stage and mpiexec pass on to their own children); 0, or throws:
// status 2 is the stage's bad input (its message is already printed),
// anything else a failure.
void run_stage_process(const std::string& stage, const std::vector<std::string>& argv) {
  std::cout.flush();
  int status = 0;
  try {
    status = process::run_tied_child(argv, {SIGTERM, ""});
  } catch (const std::runtime_error& e) {
    throw RunFailure(fmt::format("cannot start the {} stage: {}", stage, e.what()));
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 2)
    throw UsageError(fmt::format("the {} stage refused its input (see above)", stage));
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw RunFailure(fmt::format("the {} stage failed ({})", stage, process::describe_wait_status(status)));
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void say(const std::string& m) {
  if (isatty(STDERR_FILENO)) std::cerr << "run: " << m << "\n";
}

// The FEM stages' ranks: as asked, or (0, the default) one per core this
// process may run on where the build found an MPI launcher, else one.
int fem_ranks_for(int requested) {
  if (requested > 0) return requested;
  if (std::string(build::mpiexec).empty()) return 1;
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) != 0) return 1;
  return std::max(1, CPU_COUNT(&set));
}

std::vector<std::string> fem_command(const PipelineOptions& o, const std::string& self, const std::string& scene,
                                     const std::string& out) {
  std::vector<std::string> a;
  if (o.fem_ranks > 1) a = mpi_launch(o.fem_ranks);
  a.insert(a.end(), {self, "fem", scene, "-o", out});
  return a;
}

// A FEM variant: the scene with another material, solved in DIR/.stage_<name>
// and moved to DIR/<name> when complete.
void run_fem_variant(const std::string& name, Scene variant, const fs::path& dir, const PipelineOptions& o,
                     const std::string& self) {
  const fs::path work = dir / (".stage_" + name);
  fs::remove_all(work);
  fs::create_directories(work);
  variant.source = (dir / "scene.resolved.toml").string() + " (" + name + ")";
  compare::write_text_atomically((work / "scene.resolved.toml").string(), resolved_scene_toml(variant) + "\n");
  run_stage_process("fem (" + name + ")", fem_command(o, self, (work / "scene.resolved.toml").string(), work.string()));
  // The variant's scene goes with its results, which replace DIR/<name> whole.
  fs::copy_file(work / "scene.resolved.toml", work / "fem" / "scene.resolved.toml");
  replace_directory(work / "fem", dir / name);
  fs::remove_all(work);
}

// The FEM stage NAME (fem, fem_lattice, fem_fitted) of DIR, whose scene is
// `solved` (the run's, or the variant's), as the same stage of the run
// SOURCE scaled by F/F_0 (fem/linear_scaling.hpp) when SOURCE solved it
// (not scaled it in turn) for a scene that the FEM reads as `solved` at
// force F_0: the stage's own scene (SOURCE's scene.resolved.toml, or the
// variant's beside its results), whose hash its summary.json records, is
// `solved` but for load.force and keys the FEM does not read. False when
// it is not: the stage is solved then.
bool scale_fem_stage(const std::string& name, const Scene& solved, const fs::path& dir, const fs::path& source) {
  const fs::path from = source / name;
  const fs::path source_scene = name == "fem" ? source / "scene.resolved.toml" : from / "scene.resolved.toml";
  if (source.empty() || !fs::exists(from / "summary.json") || !fs::exists(source_scene)) return false;
  nlohmann::json summary;
  Scene there;
  try {
    summary = compare::read_json((from / "summary.json").string());
    there = parse_scene_file(source_scene.string());
  } catch (const compare::InputFileError&) {
    return false;
  } catch (const SceneError&) {
    return false;
  }
  if (summary.contains("scaled_from") || !summary.contains("load") || !summary["load"].contains("force") ||
      !summary["load"]["force"].is_number() || summary.value("scene_hash", "") != scene_hash_text(scene_hash(there)))
    return false;
  const double source_force = summary["load"]["force"].get<double>();
  if (source_force <= 0 || there.dem.load.force != source_force ||
      scene_hash(fem_identity(there, source_force)) != scene_hash(fem_identity(solved, source_force)))
    return false;
  const double factor = solved.dem.load.force / source_force;
  const fs::path work = dir / (".scaled_" + name);
  fs::remove_all(work);
  fs::create_directories(work);
  try {
    fem::write_scaled_stage(from, work, factor, solved.dem.load.force, scene_hash_text(scene_hash(solved)),
                            {{"run", fs::relative(source, dir).string()},
                             {"scene_hash", summary["scene_hash"]},
                             {"force", source_force}});
  } catch (const std::runtime_error& e) {
    fs::remove_all(work);
    throw RunFailure(fmt::format("{} (scaled from {}): {}", name, from.string(), e.what()));
  }
  // A variant's scene goes with its results, as run_fem_variant writes it.
  if (name != "fem") {
    Scene v = solved;
    v.source = (dir / "scene.resolved.toml").string() + " (" + name + ")";
    compare::write_text_atomically((work / "scene.resolved.toml").string(), resolved_scene_toml(v) + "\n");
  }
  replace_directory(work, dir / name);
  say(fmt::format("{}: scaled by {:.6g} from {}", name, factor, from.string()));
  return true;
}

// The FEM stages: the scene's material, then (with variants) the cubic
// box of the lattice's constants and the isotropic box of the DEM's fitted
// nu; each is reused when DIR already holds it.
void run_fem_stages(const Scene& scene, const fs::path& dir, const fs::path& scene_file, const PipelineOptions& o,
                    const std::string& self, StageTimes& times) {
  const fs::path scaled_from = o.fem_scaled_from;
  if (fs::exists(dir / "fem" / "summary.json")) {
    say("fem: reusing " + (dir / "fem").string());
  } else {
    const auto t0 = std::chrono::steady_clock::now();
    if (!scale_fem_stage("fem", scene, dir, scaled_from)) {
      say("fem ...");
      run_stage_process("fem", fem_command(o, self, scene_file.string(), dir.string()));
    }
    times["fem"] = seconds_since(t0);
  }
  if (o.fem_variants && scene.fem.material != fem::Material::lattice) {
    if (fs::exists(dir / "fem_lattice" / "summary.json")) {
      say("fem_lattice: reusing");
    } else {
      Scene v = scene;
      v.fem.material = fem::Material::lattice;
      const auto t0 = std::chrono::steady_clock::now();
      if (!scale_fem_stage("fem_lattice", v, dir, scaled_from)) {
        say("fem (cubic, from the lattice) ...");
        run_fem_variant("fem_lattice", v, dir, o, self);
      }
      times["fem_lattice"] = seconds_since(t0);
    }
  }
  double g = 0;
  const std::optional<double> nu = fitted_dem_nu(dir.string(), scene, &g);
  const std::string refusal = nu ? fitted_nu_refusal(*nu) : "";
  if (o.fem_variants && nu && refusal.empty() && !fs::exists(dir / "fem_fitted" / "summary.json")) {
    Scene v = scene;
    v.fem.material = fem::Material::isotropic;
    v.fem.poisson_ratio = *nu;
    v.fem.youngs_modulus = 2 * g * (1 + *nu);  // E from the fitted G, so displacements compare too
    const auto t0 = std::chrono::steady_clock::now();
    // Scaled only where the source's fitted solid is this one's (the same nu and E).
    if (!scale_fem_stage("fem_fitted", v, dir, scaled_from)) {
      say(fmt::format("fem (isotropic, fitted nu = {:.4f}) ...", *nu));
      run_fem_variant("fem_fitted", v, dir, o, self);
    }
    times["fem_fitted"] = seconds_since(t0);
  } else if (o.fem_variants && nu && !refusal.empty()) {
    say("fem_fitted: skipped, " + refusal);
  }
}

}  // namespace

std::string run_pipeline(const Scene& scene, const std::string& dir_arg, const PipelineOptions& o) {
  const fs::path dir(dir_arg);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw UsageError(fmt::format("cannot create {}: {}", dir.string(), ec.message()));
  const RunDirectoryLock lock(dir);
  lock.hand_to_children();  // its stages write under this lock
  const std::string resolved = resolved_scene_toml(scene) + "\n";
  const fs::path scene_file = dir / "scene.resolved.toml";
  if (fs::exists(scene_file)) {
    // Results already in DIR are reused only if they belong to the same scene.
    const Scene there = parse_scene_file(scene_file.string());
    if (resolved_scene_toml(there) != resolved_scene_toml(parse_scene_string(resolved, scene_file.string())))
      throw UsageError(fmt::format("{}: DIR holds a run of a different scene; give another -o DIR or remove it",
                                   scene_file.string()));
  } else {
    compare::write_text_atomically(scene_file.string(), resolved);
  }
  const std::string self = self_path();
  StageTimes times;
  const std::string plane = scene.compare.plane == "base" ? "base" : "layer_" + scene.compare.plane.substr(6);

  if (o.lammps_states) {
    say("dem: the LAMMPS dumps in " + dir.string());
  } else if (fs::exists(dir / "dem" / "final.snap") && fs::exists(dir / "dem" / "initial.snap")) {
    say("dem: reusing " + (dir / "dem").string());
  } else {
    say("dem ...");
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::string> dem_args = {self, "dem", scene_file.string(), "-o", dir.string()};
    if (o.keep_settled) dem_args.push_back("--keep-settled");
    if (!o.settled_from.empty()) dem_args.insert(dem_args.end(), {"--settled-from", o.settled_from});
    run_stage_process("dem", dem_args);
    times["dem"] = seconds_since(t0);
  }
  if (fs::exists(dir / "cg" / (plane + ".csv")) && fs::exists(dir / "cg" / "base_force.csv")) {
    say("cg: reusing " + (dir / "cg").string());
  } else {
    say("cg ...");
    const auto t0 = std::chrono::steady_clock::now();
    run_stage_process("cg", {self, "cg", dir.string()});
    times["cg"] = seconds_since(t0);
  }
  if (scene.fem.enabled) run_fem_stages(scene, dir, scene_file, o, self, times);
  if (o.fit && scene.fem.enabled) {
    if (fs::exists(dir / "fit" / "summary.json")) {
      say("fit: reusing");
    } else {
      say("fit (isotropic and cubic, FEM solves in the loop) ...");
      const auto t0 = std::chrono::steady_clock::now();
      run_stage_process("fit", {self, "fit", dir.string()});
      times["fit"] = seconds_since(t0);
    }
  }
  say("compare ...");
  run_compare_stage(dir.string(), times);
  if (!scene.compare.report) return "";
  say("report ...");
  return run_report_stage(dir.string());
}

namespace {
bool registered = register_command(
    {"run", "DEM + coarse-graining + FEM + comparison + report of one scene, into DIR", 5,
     [](CLI::App& sub) -> std::function<int()> {
       auto scene = std::make_shared<std::string>();
       auto out = std::make_shared<std::string>();
       auto np = std::make_shared<int>(0);
       auto no_variants = std::make_shared<bool>(false);
       auto fit = std::make_shared<bool>(false);
       sub.add_option("scene", *scene, "Scene file (TOML)")->required();
       sub.add_option("-o,--output", *out, "Run directory (default: run_<scene name>)")
           ->check(output_directory());
       sub.add_option("--np", *np, "MPI ranks for the FEM stages (mpirun; default: one per core where MPI is installed)")
           ->check(CLI::PositiveNumber);
       sub.add_flag("--no-fem-variants", *no_variants, "Only the scene's FEM material (no cubic, no fitted nu)");
       sub.add_flag("--fit", *fit, "Also fit isotropic and cubic constants in the box (cvd fit: many FEM solves)");
       return [scene, out, np, no_variants, fit] {
         const Scene s = parse_scene_file(*scene);
         print_warnings(s.warnings);
         const std::string dir = out->empty() ? "run_" + s.name : *out;
         PipelineOptions options;
         options.fem_ranks = fem_ranks_for(*np);
         options.fem_variants = !*no_variants;
         options.fit = *fit;
         const std::string report = run_pipeline(s, dir, options);
         fmt::print("{}\n", report.empty() ? (fs::path(dir) / "compare" / "metrics.json").string() : report);
         return 0;
       };
     }});
}  // namespace

}  // namespace cvd::app
