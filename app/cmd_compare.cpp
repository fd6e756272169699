// `cvd compare DIR`: set the run's DEM and FEM fields beside each other and
// beside the analytic references (docs/model.md §7-§8); writes DIR/compare/.
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "app/build_version.hpp"
#include "app/command_registry.hpp"
#include "app/compare_stages.hpp"
#include "app/errors.hpp"
#include "app/run_directory.hpp"
#include "app/scene.hpp"
#include "build_info.hpp"
#include "compare/comparison.hpp"
#include "compare/run_dir_io.hpp"
#include "compare/run_dir_reader.hpp"
#include "compare_versions.hpp"
#include "dem/cg/grid.hpp"
#include "dem/derived.hpp"
#include "dem/snapshot_io.hpp"
#include "process/child_process.hpp"

namespace cvd::app {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string plane_grid(const std::string& plane) {
  return plane == "base" ? "base" : "layer_" + plane.substr(6);  // "layer:K" -> "layer_K"
}

compare::BaseCondition layer_base(const Scene& s) {
  switch (s.fem.base) {
    case fem::WallCondition::bonded: return compare::BaseCondition::bonded;
    case fem::WallCondition::sliding: return compare::BaseCondition::smooth;
    default:
      return s.dem.wall[static_cast<int>(dem::Wall::base)].mu > 0 ? compare::BaseCondition::bonded
                                                                  : compare::BaseCondition::smooth;
  }
}

// Seconds a stage summary reports: "wall_seconds" / "wall_time_s", or the sum
// of its "times_seconds" object. Absent summaries give nothing.
std::optional<double> summary_seconds(const json& j) {
  for (const char* k : {"wall_seconds", "wall_time_s", "wall_time", "seconds"})
    if (j.contains(k) && j[k].is_number()) return j[k].get<double>();
  if (j.contains("times_seconds") && j["times_seconds"].is_object()) {
    double s = 0;
    for (const auto& v : j["times_seconds"]) if (v.is_number()) s += v.get<double>();
    return s;
  }
  return std::nullopt;
}

// Every string or number under a key naming a version, from a stage summary.
void collect_versions(const json& j, const std::string& prefix, std::map<std::string, json>& out) {
  if (!j.is_object()) return;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const bool named = it.key().find("version") != std::string::npos || it.key() == "reference";
    if (named && (it.value().is_string() || it.value().is_number()))
      out[prefix + "." + it.key()] = it.value();
    else if (it.value().is_object() && it.key().find("version") != std::string::npos)
      for (auto v = it.value().begin(); v != it.value().end(); ++v) out[prefix + "." + v.key()] = v.value();
  }
}

}  // namespace

DemDisplacement dem_slice_displacement(const std::string& dir_arg, const Scene& scene) {
  const fs::path dir(dir_arg);
  const fs::path a = dir / "dem" / "initial.snap", b = dir / "dem" / "final.snap";
  DemDisplacement out;
  if (!fs::exists(a) || !fs::exists(b)) return out;
  dem::Snapshot s0, s1;
  try {
    s0 = dem::read_snapshot(a.string());
    s1 = dem::read_snapshot(b.string());
  } catch (const dem::SnapshotReadError& e) {
    throw UsageError(e.what());
  }
  check_scene_of(a, s0.scene_hash, scene, dir);
  check_scene_of(b, s1.scene_hash, scene, dir);
  // The two (010) lattice planes nearest y = 0 lie at y = +-a/4.
  const double half = 0.5 * dem::lattice_constant(scene.dem.particle);
  for (std::size_t i = 0; i < s0.size(); ++i) {
    const auto& p = s0.position[i];
    if (std::abs(p[1]) >= half) continue;
    out.x.push_back(p[0]), out.y.push_back(p[1]), out.z.push_back(p[2]);
    out.ux.push_back(s1.position[i][0] - p[0]);
    out.uy.push_back(s1.position[i][1] - p[1]);
    out.uz.push_back(s1.position[i][2] - p[2]);
  }
  out.present = !out.x.empty();
  return out;
}

std::optional<double> fitted_dem_nu(const std::string& dir, const Scene& scene, double* shear_modulus) {
  const DemDisplacement d = dem_slice_displacement(dir, scene);
  if (!d.present) return std::nullopt;
  try {
    const compare::ElasticFit f = compare::fit_poisson_and_shear({d.x, d.y, d.z, d.ux, d.uy, d.uz},
                                                                 scene.dem.load.force,
                                                                 dem::derive(scene.dem).top_height, 1.0, true);
    if (shear_modulus) *shear_modulus = f.shear_modulus;
    return f.nu;
  } catch (const std::runtime_error&) {
    return std::nullopt;
  }
}

std::string fitted_nu_refusal(double nu) {
  if (!std::isfinite(nu)) return "the fitted nu is not a number";
  if (nu < 0)
    return fmt::format("the fitted nu = {:.4f} is negative: an artefact of the half-space fit in the confined "
                       "box, not passed on to an FEM run", nu);
  if (nu >= 0.5) return fmt::format("the fitted nu = {:.4f} is not below 0.5 (no compressible solid)", nu);
  return "";
}

namespace {

// The comparison's settings from the scene: the load and its height, the
// box, the Poisson ratio of the references, the CG kernel, the base
// condition of the layer solution and the scene's [compare] table.
compare::ComparisonSettings comparison_settings(const Scene& scene, const dem::DerivedNumbers& d) {
  compare::ComparisonSettings s;
  s.force = scene.dem.load.force;
  s.z_load = d.top_height;
  s.lx = d.lx;
  s.ly = d.ly;
  s.nu = scene.fem.poisson_ratio;
  s.omega = scene.cg.omega;
  s.cutoff = scene.cg.cutoff;
  s.base = layer_base(scene);
  s.config = scene.compare;
  return s;
}

// Where the comparison finds its fields in DIR: the plane compared, which
// stages ran, and how many points each grid has.
compare::RunDirLayout run_dir_layout(const fs::path& dir, const Scene& scene, const dem::DerivedNumbers& d) {
  compare::RunDirLayout layout{dir.string(), plane_grid(scene.compare.plane), scene.fem.enabled,
                               scene.cg.side_walls, {}};
  for (const auto& g : cg::requested_grids(scene.cg, scene.dem)) layout.grid_points[g.name] = g.size();
  // The base's wall map (base_force.csv) is on the base grid whether or not cg.base asks for its stress.
  layout.grid_points["base"] = cg::horizontal_plane("base", 0.0, d.lx, d.ly, scene.cg.spacing).size();
  return layout;
}

// What the stages' summaries in DIR tell the record: each stage's seconds
// and versions, and each FEM variant's material and the elastic constants
// it solved with (and why: the lattice's kt). InputFileError when one is
// unreadable.
void record_stage_summaries(const fs::path& dir, compare::RunRecord& run) {
  for (const std::string& stage : {std::string("dem"), std::string("cg"), std::string("fem"),
                                   std::string("fem_lattice"), std::string("fem_fitted")}) {
    const fs::path summary = dir / stage / "summary.json";
    if (!fs::exists(summary)) continue;
    const json j = compare::read_json(summary.string());
    if (auto secs = summary_seconds(j)) run.timings_seconds.stages[stage] = *secs;
    collect_versions(j, stage, run.versions);
    if (j.contains("material") && j["material"].is_string()) run.fem_labels[stage] = j["material"];
    const auto number = [&](const char* k) { return j.contains(k) && j[k].is_number(); };
    if (number("C11") && number("C12") && number("C44")) {
      compare::FemConstants c{
          j.contains("material") && j["material"].is_string() ? j["material"].get<std::string>() : "",
          j["C11"].get<double>(), j["C12"].get<double>(), j["C44"].get<double>(), std::nullopt};
      if (j.contains("lattice")) c.lattice = j["lattice"];
      run.fem_constants[stage] = c;
    }
  }
}

// The DEM's own displacements (particle centres near the central slice),
// where the run directory holds none: added to the comparison's input, and
// returned as the table written beside its results.
std::optional<compare::OutputTable> add_dem_slice_displacement(const fs::path& dir, const Scene& scene,
                                                               compare::ComparisonInput& input) {
  if (input.slice_displacement.count("dem")) return std::nullopt;
  const DemDisplacement u = dem_slice_displacement(dir.string(), scene);
  if (!u.present) return std::nullopt;
  input.slice_displacement["dem"] = {u.x, u.y, u.z, u.ux, u.uy, u.uz};
  return compare::OutputTable{"dem_slice_displacement", {"x", "y", "z", "u_x", "u_y", "u_z"},
                              {u.x, u.y, u.z, u.ux, u.uy, u.uz}};
}

// The comparison itself (compare/comparison.hpp); inputs it refuses are a
// failure of the run, exit 1.
compare::ComparisonResult compare_fields(const compare::ComparisonInput& input, compare::PartClock& clock) {
  try {
    return compare::run_comparison(input, &clock);
  } catch (const std::invalid_argument& e) {
    throw RunFailure(std::string("comparison: ") + e.what());
  }
}

// The versions of what made the results: cvd, deal.II, gmsh (when there is
// one to ask), the compiler and nlohmann_json.
void record_tool_versions(std::map<std::string, json>& versions) {
  versions["cvd"] = build_version();
  versions["deal.II"] = compare::dealii_version;
  std::string gmsh_version;
  try {
    if (process::run_tied_child_capturing({build::gmsh, "--version"}, &gmsh_version, 128) == 0) {
      gmsh_version = gmsh_version.substr(0, gmsh_version.find_first_of("\r\n"));
      if (!gmsh_version.empty()) versions["gmsh"] = gmsh_version;
    }
  } catch (const std::runtime_error&) {
    // no gmsh to ask: the version is left out
  }
  versions["compiler"] = __VERSION__;
  versions["nlohmann_json"] = fmt::format("{}.{}.{}", NLOHMANN_JSON_VERSION_MAJOR, NLOHMANN_JSON_VERSION_MINOR,
                                          NLOHMANN_JSON_VERSION_PATCH);
}

// The scene's numbers as the record names them, with the Poisson ratio the
// comparison fitted to the DEM.
compare::SceneRecord scene_record(const Scene& scene, const dem::DerivedNumbers& d, std::optional<double> fitted_nu) {
  return {scene.name,
          scene.source,
          d.particles,
          {scene.dem.box.nx, scene.dem.box.ny, scene.dem.box.layers, d.lx, d.ly},
          d.top_height,
          scene.dem.load.force,
          scene.dem.load.particles,
          scene.dem.contact.mu,
          scene.dem.wall[0].mu,
          scene.dem.contact.kn,
          scene.dem.contact.kt,
          d.t_c_pair,
          d.e_pair,
          d.dt,
          scene.fem.poisson_ratio,
          scene.cg.omega,
          fitted_nu};
}

// The solids fitted in the box (cvd fit), where that stage ran, and whether
// the fitted nu made the fem_fitted variant, and why not.
void record_fitted_solids(const fs::path& dir, std::optional<double> fitted_nu, compare::RunRecord& run) {
  if (const fs::path f = dir / "fit" / "summary.json"; fs::exists(f)) {
    try {
      run.fitted_in_box = compare::read_json(f.string());
    } catch (const compare::InputFileError& e) {
      throw UsageError(e.what());
    }
  }
  if (!fitted_nu) return;
  const std::string refusal = fitted_nu_refusal(*fitted_nu);
  run.fem_fitted = compare::FemFittedRecord{*fitted_nu, fs::exists(dir / "fem_fitted" / "summary.json"),
                                            std::nullopt};
  if (!refusal.empty()) run.fem_fitted->skipped_because = refusal;
}

}  // namespace

// The stage: read the run's scene and fields, compare them, record what
// made them, and write DIR/compare whole.
void run_compare_stage(const std::string& dir_arg, const StageTimes& times) {
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path dir(dir_arg);
  if (!fs::is_directory(dir)) throw UsageError(dir_arg + ": not a directory");
  const RunDirectoryLock lock(dir);
  const fs::path scene_path = dir / "scene.resolved.toml";
  if (!fs::exists(scene_path)) throw UsageError(scene_path.string() + ": missing (not a run directory?)");
  const Scene scene = parse_scene_file(scene_path.string());
  check_stage_files(dir, scene, false);  // every stage summary belongs to this scene
  const dem::DerivedNumbers d = dem::derive(scene.dem);

  // Reading: the fields, the stages' summaries and the DEM's displacements.
  const compare::RunDirLayout layout = run_dir_layout(dir, scene, d);
  const compare::ComparisonSettings settings = comparison_settings(scene, d);
  compare::RunRecord run;
  compare::PartClock clock;
  compare::ComparisonInput input;
  std::optional<compare::OutputTable> dem_u;
  {
    const compare::PartClock::Scope reading(&clock, "reading");
    try {
      input = compare::read_comparison_input(layout, settings);
      record_stage_summaries(dir, run);
    } catch (const compare::InputFileError& e) {
      throw UsageError(e.what());
    }
    for (const auto& [stage, secs] : times) run.timings_seconds.stages[stage] = secs;
    dem_u = add_dem_slice_displacement(dir, scene, input);
  }

  compare::ComparisonResult result = compare_fields(input, clock);
  if (dem_u) result.tables.push_back(*dem_u);

  // The record beside the results: versions, seconds, the scene, the fits.
  record_tool_versions(run.versions);
  run.timings_seconds.stages["compare"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.scene = scene_record(scene, d, result.fitted_nu);
  record_fitted_solids(dir, result.fitted_nu, run);
  run.scene_hash = scene_hash_text(scene_hash(scene));

  // Written into DIR/.compare.partial, which replaces DIR/compare only when complete.
  StageDirectory stage(dir, "compare");
  const std::optional<compare::Verdict> verdict = compare::write_comparison(stage.path().string(), result, run, &clock);
  stage.commit();
  if (verdict) fmt::print("compare: {}\n", verdict->text);
}

json force_sweep_summary(const std::vector<std::string>& dirs, double tolerance) {
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> series;
  json runs = json::array();
  for (const std::string& d : dirs) {
    const compare::ComparisonMetrics m =
        compare::read_metrics((fs::path(d) / "compare" / "metrics.json").string()).comparison;
    const double applied = m.settings.force;
    json run = {{"dir", d}, {"force", applied}};
    if (m.plane.sources)
      for (const auto& [source, metrics] : *m.plane.sources) {
        const double fb = metrics.profile.fitted_force;
        series[source].first.push_back(applied);
        series[source].second.push_back(fb);
        run[source] = fb / applied;
      }
    runs.push_back(run);
  }
  json regimes = json::object();
  for (const auto& [name, fa] : series) {
    const compare::LinearRegime lin = compare::linear_regime(fa.first, fa.second, tolerance);
    regimes[name] = lin.found ? json{{"force_lo", lin.force_lo}, {"force_hi", lin.force_hi},
                                     {"mean_ratio", lin.mean_ratio}, {"runs", lin.count}}
                              : json(nullptr);
  }
  return {{"runs", runs}, {"tolerance", tolerance}, {"linear_regime", regimes},
          {"definition", "longest run of consecutive forces whose F_B/F_app agree within a factor 1 + tolerance"}};
}

namespace {

bool registered = register_command(
    {"compare", "Compare a run's DEM and FEM fields with each other and with Boussinesq/layer", 50,
     [](CLI::App& sub) -> std::function<int()> {
       auto dirs = std::make_shared<std::vector<std::string>>();
       auto sweep = std::make_shared<std::string>();
       auto tolerance = std::make_shared<double>(0.05);
       sub.add_option("dir", *dirs, "Run directory (scene.resolved.toml, cg/, fem/); several for a force sweep")
           ->required();
       sub.add_option("--sweep", *sweep, "With several DIRs: write the force sweep's linear regime to this JSON file");
       sub.add_option("--tolerance", *tolerance, "Linear regime: largest relative spread of F_B/F_app")
           ->check(CLI::PositiveNumber);
       return [dirs, sweep, tolerance] {
         for (const std::string& d : *dirs) {
           run_compare_stage(d);
           fmt::print("compare: wrote {}\n", (fs::path(d) / "compare" / "metrics.json").string());
         }
         if (dirs->size() > 1 || !sweep->empty()) {
           json summary;
           try {
             summary = force_sweep_summary(*dirs, *tolerance);
           } catch (const compare::InputFileError& e) {
             throw UsageError(e.what());
           } catch (const json::exception& e) {
             throw UsageError(std::string("force sweep: unexpected metrics content (") + e.what() + ")");
           }
           if (sweep->empty()) {
             fmt::print("{}\n", summary.dump(2));
           } else {
             compare::write_text_atomically(*sweep, summary.dump(2) + "\n");
             fmt::print("compare: wrote {}\n", *sweep);
           }
         }
         return 0;
       };
     }});
}  // namespace

}  // namespace cvd::app
