// `cvd study STUDY [-o DIR]`: a sweep of one scene key (docs/design.md, docs/model.md
// §8's reference study). One run directory per value (each a `cvd run` of the
// scene with that key set), the per-run metrics (width, width ratio, F_B/F_app,
// shape class, dip, misfits) in DIR/study.json and a page DIR/study.html with
// each metric against the swept value and the base profiles overlaid, scaled by
// their maximum. A force sweep (load.force) also gets the linear regime of
// F_B/F_app (compare/fit.hpp linear_regime).
//
// The study file (TOML):
//   scene = "scenes/demo.toml"   # relative to the study file; "builtin:demo" for the demo
//   sweep = "contact.mu"         # a dotted scene key (box.n, box.layers, box.ny, load.force, ...)
//   values = [0, 1]              # at least two, no repeats; each validated by the scene parser
//   forces = [0.25, 0.5, 1, 2]   # shorthand for sweep = "load.force", values = forces
//   tolerance = 0.05             # linear regime: F_B/F_app within a factor 1 + tolerance
//   route = "linear"             # optional: dem.route for every run (cheap responses)
//   fem = false                  # optional: also the FEM stages of every run (default false)
// --dry-run lists the runs with an estimate of their time (app/study_cost.hpp).
// A study rerun with the same command resumes: a run already in DIR is kept
// when it is complete and was made from the same scene by the same cvd
// version (kept_run_reason); any other run directory there is removed and
// runs again. study.json records each run's seconds per stage.
// --lammps DIR writes the runs as LAMMPS decks with job scripts instead
// (app/study_cluster.hpp, docs/cluster.md), and --collect DIR makes the
// study's page from those runs' dumps.
// A study file of one key, `studies = ["a.toml", ...]`, lists studies: each
// runs into DIR/<stem> as its own `cvd study` would, then DIR/validity.json
// and DIR/validity.html map them all (app/study_validity.hpp).
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "app/build_version.hpp"
#include "app/chart_script.hpp"
#include "app/command_registry.hpp"
#include "app/compare_stages.hpp"
#include "app/errors.hpp"
#include "app/study_cluster.hpp"
#include "app/study_cost.hpp"
#include "app/study_validity.hpp"
#include "app/toml_section.hpp"
#include "app/warnings.hpp"
#include "build_info.hpp"
#include "compare/metrics.hpp"
#include "compare/run_dir_io.hpp"
#include "dem/derived.hpp"
#include "demo_scene.hpp"
#include "process/child_process.hpp"
#include "study_script.hpp"

namespace cvd::app {
namespace fs = std::filesystem;

namespace {

// One run of the sweep: the scene with the swept key set to one value.
struct StudyRun {
  Scene scene;
  std::string value_text;  // the value as TOML writes it (for names and the page)
  nlohmann::json value;    // the same for study.json
};

struct Study {
  std::string name;
  std::string key = "load.force";
  std::vector<StudyRun> runs;
  double tolerance = 0.05;
  bool fem = false;
  std::string route;  // empty: the scene's own
};

std::string value_text(const toml::node& v) {
  if (v.is_floating_point())
    return fmt::format("{}", v.value_or(0.0));  // shortest round trip: 0.1, not 0.10000000000000001
  std::ostringstream o;
  v.visit([&](const auto& x) { o << x; });
  std::string t = o.str();
  if (t.size() >= 2 && (t.front() == '"' || t.front() == '\'')) t = t.substr(1, t.size() - 2);
  return t;
}

// Sets the dotted key in a scene table (tables on the way are created); false
// when a part of the path is a value, not a table.
bool set_dotted(toml::table& root, const std::string& key, const toml::node& value) {
  toml::table* t = &root;
  std::size_t start = 0;
  for (std::size_t dot = key.find('.'); dot != std::string::npos; dot = key.find('.', start)) {
    const std::string part = key.substr(start, dot - start);
    start = dot + 1;
    if (!t->contains(part)) t->insert(part, toml::table{});
    t = (*t)[part].as_table();
    if (!t) return false;
  }
  value.visit([&](const auto& x) { t->insert_or_assign(key.substr(start), x); });
  return true;
}

// The scene a study sweeps: the built-in demo, or a file beside the study.
// Returns its text and the name its errors carry.
std::pair<std::string, std::string> study_scene_text(const TomlSection& top, const std::string& path,
                                                     const std::string& scene) {
  if (scene == "builtin:demo") return {demo_scene_toml, "<builtin:demo>"};
  const fs::path p = fs::path(path).parent_path() / scene;
  if (!fs::is_regular_file(p)) top.fail("scene", fmt::format("'{}' is not a file", p.string()));
  std::ifstream f(p);
  std::stringstream text;
  text << f.rdbuf();
  return {text.str(), p.string()};
}

// The swept values: `forces` (sorted), or `sweep` (the dotted scene key,
// into `key`) + `values`; at least two, none twice.
toml::array swept_values(const TomlSection& top, const toml::table& root, std::string& key) {
  const bool by_forces = top.has("forces");
  if (by_forces && (top.has("sweep") || top.has("values")))
    top.fail("forces", "give either forces or sweep + values, not both");
  if (!by_forces && !top.has("sweep")) top.fail("sweep", "missing: the dotted scene key to sweep (or forces)");
  if (!by_forces && !top.has("values")) top.fail("values", "missing: the values of the swept key");
  const std::string list_key = by_forces ? "forces" : "values";
  toml::array values;
  if (by_forces) {
    std::vector<double> forces = top.number_list("forces", Range::positive);
    std::sort(forces.begin(), forces.end());
    for (double f : forces) values.push_back(f);
  } else {
    key = top.string("sweep", "");
    if (key.empty() || key.front() == '.' || key.back() == '.' || key.find("..") != std::string::npos ||
        key == "name")
      top.fail("sweep", fmt::format("'{}' is not a dotted scene key such as contact.mu", key));
    const toml::array* list = root["values"].as_array();
    if (!list) top.fail("values", "expected a list of values");
    for (const toml::node& v : *list)
      if (v.is_table() || v.is_array()) top.fail("values", "each value must be a number, a string or a boolean");
    values = *list;
  }
  if (values.size() < 2) top.fail(list_key, "a sweep needs at least two values");
  for (std::size_t a = 0; a < values.size(); ++a)
    for (std::size_t b = 0; b < a; ++b)
      if (value_text(*values.get(a)) == value_text(*values.get(b)))
        top.fail(list_key, fmt::format("value {} given twice", value_text(*values.get(a))));
  return values;
}

// One run of the study: the scene with the swept key set to `v`, through
// the scene parser, whose refusal names the study's key.
StudyRun run_of_value(const TomlSection& top, const toml::table& scene_table, const std::string& scene_source,
                      const std::string& key, const std::string& list_key, const toml::node& v) {
  toml::table t = scene_table;
  if (!set_dotted(t, key, v)) top.fail("sweep", fmt::format("'{}' runs through a value, not a table", key));
  std::ostringstream text;
  text << t;
  StudyRun r;
  r.value_text = value_text(v);
  r.value = v.is_number()    ? nlohmann::json(v.value_or(0.0))
            : v.is_boolean() ? nlohmann::json(v.value_or(false))
                             : nlohmann::json(r.value_text);
  try {
    r.scene = parse_scene_string(text.str(), scene_source);
  } catch (const SceneError& e) {
    // The scene parser's message without its location (a generated text's line).
    std::string what = e.what();
    const std::string marker = "key '" + e.key() + "': ";
    if (const std::size_t at = what.find(marker); !e.key().empty() && at != std::string::npos)
      what = what.substr(at + marker.size());
    const bool bad_key = what.find("unknown key") != std::string::npos && list_key != "forces";
    top.fail(bad_key ? "sweep" : list_key,
             fmt::format("scene key '{}' = {}: {}", e.key().empty() ? key : e.key(), r.value_text, what));
  }
  return r;
}

// A study file (docs/scenes.md, studies): the scene, the swept values, one
// scene per value, the study's own keys.
Study parse_study(const std::string& path) {
  if (!fs::is_regular_file(path)) throw UsageError(path + ": no such study file");
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw SceneError(path, static_cast<int>(e.source().begin.line), "", std::string(e.description()));
  }
  TomlSection top(path, &root, "", {"scene", "forces", "sweep", "values", "tolerance", "route", "fem"});
  top.reject_unknown_keys();
  Study s;
  if (!top.has("scene")) top.fail("scene", "missing: the scene file to sweep");
  const std::string scene = top.string("scene", "");
  const auto [scene_text, scene_source] = study_scene_text(top, path, scene);
  const Scene base = parse_scene_string(scene_text, scene_source);  // its own errors name its own file
  s.name = base.name;
  const toml::table scene_table = toml::parse(scene_text, scene_source);

  const toml::array values = swept_values(top, root, s.key);
  const std::string list_key = top.has("forces") ? "forces" : "values";
  // Each value through the scene parser: a bad key or value names the study's line.
  for (const toml::node& v : values) s.runs.push_back(run_of_value(top, scene_table, scene_source, s.key, list_key, v));
  s.tolerance = top.number("tolerance", 0.05, Range::positive);
  if (top.has("route")) s.route = top.choice("route", "dynamics", {"dynamics", "linear", "minimiser", "auto"});
  s.fem = top.boolean("fem", false);
  for (auto& r : s.runs) {
    if (!s.route.empty())
      r.scene.dem.protocol.route = s.route == "dynamics"    ? dem::Route::dynamics
                                   : s.route == "minimiser" ? dem::Route::minimiser
                                   : s.route == "linear"    ? dem::Route::linear
                                                            : dem::Route::automatic;
    r.scene.fem.enabled = s.fem;
    r.scene.compare.report = false;  // one page for the study, not one per run
  }
  return s;
}

// DIR/force_<F> for a force sweep (as before), DIR/<key with _>_<value> otherwise.
std::string run_dir_name(const std::string& key, const StudyRun& r) {
  if (key == "load.force") return fmt::format("force_{:g}", r.scene.dem.load.force);
  std::string name = key + "_";
  for (char& c : name)
    if (c == '.') c = '_';
  for (char c : r.value_text)
    name += std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+' ? c : '_';
  return name;
}

// The per-run numbers of docs/model.md §8 from a run's metrics.json: per source
// (dem, fem, ...) width, width ratio, F_B/F_app, shape class and dip, misfits.
nlohmann::json run_metrics(const compare::PlaneMetrics& plane) {
  nlohmann::json out = nlohmann::json::object();
  auto nullable = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); };
  if (plane.sources)
    for (const auto& [source, src] : *plane.sources) {
      const compare::ProfileMetrics& p = src.profile;
      out[source] = {{"fwhm", nullable(p.fwhm)},
                     {"width_ratio", nullable(p.width_ratio)},
                     {"width_ratio_formula", nullable(p.width_ratio_formula)},
                     {"fitted_force_over_applied", p.fitted_force_over_applied},
                     {"misfit", src.misfit ? nlohmann::json(*src.misfit) : nlohmann::json::object()},
                     {"shape_class", compare::to_string(p.shape.shape)},
                     {"dip", p.shape.dip}};
    }
  return out;
}

const char* route_name(dem::Route route) {
  return route == dem::Route::dynamics    ? "dynamics"
         : route == dem::Route::linear    ? "linear"
         : route == dem::Route::minimiser ? "minimiser"
                                          : "auto";
}

// Why a run directory left by an earlier study may be kept as it is: "" when
// it must run (again), with *why saying what differs. Kept only when complete
// (compare/metrics.json written last), of the same scene (its resolved scene
// reads back to this run's) and by the same cvd version (metrics.json
// versions.cvd, app/build_info.hpp).
bool keep_run(const Scene& scene, const fs::path& run_dir, std::string* why) {
  const fs::path scene_file = run_dir / "scene.resolved.toml", metrics = run_dir / "compare" / "metrics.json";
  if (!fs::exists(run_dir)) return *why = "not run yet", false;
  if (!fs::exists(scene_file) || !fs::exists(metrics)) return *why = "incomplete", false;
  try {
    // Both read under the same source name: the resolved text names it.
    const std::string here =
        resolved_scene_toml(parse_scene_string(resolved_scene_toml(scene) + "\n", scene_file.string()));
    if (resolved_scene_toml(parse_scene_file(scene_file.string())) != here) return *why = "another scene", false;
  } catch (const SceneError&) {
    return *why = "its scene does not parse", false;
  }
  std::string version;
  try {
    const compare::RunRecord run = compare::read_metrics(metrics.string()).run;
    const auto v = run.versions.find("cvd");
    if (v == run.versions.end() || !v->second.is_string()) return *why = "no recorded cvd version", false;
    version = v->second.get<std::string>();
  } catch (const compare::InputFileError&) {
    return *why = "its metrics.json does not read as this version's", false;
  }
  if (version != build_version())
    return *why = fmt::format("made by cvd {}, this is cvd {}", version, build_version()), false;
  *why = fmt::format("same scene, cvd {}", version);
  return true;
}

// The seconds each stage of a run took, as its compare/metrics.json recorded
// them (the stages' summary.json figures and the pipeline's wall times).
nlohmann::json run_seconds(const compare::RunRecord& run) { return run.timings_seconds.stages; }

// The page: DIR/study.html from DIR/study.json (compare/study_report.py, embedded).
int run_study_page(const fs::path& dir) {
  const ChartScript script(dir / ".study_report", "study_report.py", compare::study_script);
  return script.run(dir.string(), (dir / "study.html").string());
}

// What --dry-run found for one study: its runs, those it would keep, and
// the estimated seconds of the rest with its page.
struct DryRunTotals {
  std::size_t runs = 0, kept = 0;
  double seconds = 0;
};

// --dry-run: one line per run (kept, or its particles, route and estimated
// seconds per stage) and the study's total; runs nothing.
DryRunTotals dry_run_study(const Study& study, const fs::path& dir) {
  // Runs an earlier study left that would be kept cost nothing.
  DryRunTotals t;
  t.seconds = study_page_seconds;
  t.runs = study.runs.size();
  for (const StudyRun& r : study.runs) {
    const fs::path run_dir = dir / run_dir_name(study.key, r);
    std::string why;
    if (keep_run(r.scene, run_dir, &why)) {
      ++t.kept;
      fmt::print("study: {} = {} -> {} (kept: {})\n", study.key, r.value_text, run_dir.string(), why);
      continue;
    }
    // A force sweep settles once (run_study): the later runs only respond.
    const RunCost c = estimate_run_cost(r.scene, !(study.key == "load.force" && &r != &study.runs.front()));
    t.seconds += c.total();
    fmt::print(
        "study: {} = {} -> {} ({} particles, {}, estimated {:.3g} s: dem {:.3g}, cg {:.3g}, fem {:.3g}, "
        "other {:.3g})\n",
        study.key, r.value_text, run_dir.string(), dem::derive(r.scene.dem).particles,
        route_name(r.scene.dem.protocol.route), c.total(), c.dem, c.cg, c.fem, c.fixed);
  }
  fmt::print("study: {} runs ({} kept), estimated {:.3g} s in all ({:.2g} h) with the page\n", t.runs, t.kept,
             t.seconds, t.seconds / 3600);
  return t;
}

void print_estimate_note() {
  fmt::print(
      "study: an estimate, not a measurement: measured throughput of this CPU class (AVX2, 2 cores; "
      "bench/*/RESULTS.md), dynamics at {:.2g} particle-steps/s over a typical {:.2g}-step settle and "
      "{:.2g}-step response (each capped at dem.max_steps), the static routes at {:.2g} s per particle; "
      "a frictional settle or a static route falling back to dynamics can take several times more\n",
      dem_particle_steps_per_second, dem_settle_steps, dem_response_steps, dem_static_seconds_per_particle);
}

// Every run of the study into DIR: run, or kept when DIR holds it already
// (keep_run), or with `collected` made from the LAMMPS dumps there. Returns
// the run directories in the study's order.
std::vector<std::string> run_every_run(const Study& study, const fs::path& dir, int np, bool collected) {
  std::vector<std::string> runs;
  // A force sweep settles once: the force does not enter the settle, so
  // every later run starts from the first run's settled state (cvd dem
  // --settled-from, bit for bit the state it would settle to itself).
  const bool share_settle = study.key == "load.force";
  std::string settled_from;
  for (const StudyRun& r : study.runs) {
    const std::string run_dir = (dir / run_dir_name(study.key, r)).string();
    if (collected) {
      fmt::print("study: {} = {} -> {} (LAMMPS dumps)\n", study.key, r.value_text, run_dir);
      std::cout.flush();
      collect_lammps_run(run_dir, r.scene, np);
      runs.push_back(run_dir);
      continue;
    }
    std::string why;
    const bool kept = keep_run(r.scene, run_dir, &why);
    fmt::print("study: {} = {} -> {} ({}: {})\n", study.key, r.value_text, run_dir, kept ? "kept" : "runs", why);
    std::cout.flush();
    if (kept) {
      if (share_settle && settled_from.empty() && fs::exists(fs::path(run_dir) / "dem" / "settled.bin"))
        settled_from = run_dir;
      runs.push_back(run_dir);
      continue;
    }
    // Only a run directory of this study's (or an empty one) is removed.
    if (fs::exists(run_dir) && !fs::is_empty(run_dir) && !fs::exists(fs::path(run_dir) / "scene.resolved.toml"))
      throw UsageError(fmt::format("{}: not a run directory; give another -o DIR or remove it", run_dir));
    fs::remove_all(run_dir);
    PipelineOptions options;
    options.fem_ranks = np;
    options.fem_variants = true;  // the lattice and fitted-nu solids too: the verdict weighs them
    options.keep_settled = share_settle && settled_from.empty();
    options.settled_from = settled_from;
    run_pipeline(r.scene, run_dir, options);
    // A reused first run may have kept no settled state: then each settles.
    if (options.keep_settled && fs::exists(fs::path(run_dir) / "dem" / "settled.bin")) settled_from = run_dir;
    runs.push_back(run_dir);
  }
  return runs;
}

// DIR/study.json: the runs' metrics, verdicts, seconds and DEM profiles (and
// a force sweep's linear regime), read back from their compare/metrics.json.
nlohmann::json study_summary(const Study& study, const std::string& file, const std::vector<std::string>& runs,
                             bool collected) {
  nlohmann::json summary;
  if (study.key == "load.force") {
    summary = force_sweep_summary(runs, study.tolerance);
  } else {
    summary["runs"] = nlohmann::json::array();
    for (const std::string& d : runs) summary["runs"].push_back({{"dir", d}});
  }
  summary["seconds"] = nlohmann::json::object();  // per stage, over every run
  for (std::size_t k = 0; k < runs.size(); ++k) {
    nlohmann::json& run = summary["runs"][k];
    const StudyRun& r = study.runs[k];
    run["value"] = r.value;
    compare::MetricsFile m;
    try {
      m = compare::read_metrics((fs::path(runs[k]) / "compare" / "metrics.json").string());
    } catch (const compare::InputFileError& e) {
      throw UsageError(e.what());
    }
    run["metrics"] = run_metrics(m.comparison.plane);
    run["verdict"] = m.verdict ? nlohmann::json(*m.verdict) : nlohmann::json();
    run["seconds"] = run_seconds(m.run);
    for (auto it = run["seconds"].begin(); it != run["seconds"].end(); ++it)
      summary["seconds"][it.key()] = summary["seconds"].value(it.key(), 0.0) + it.value().get<double>();
    // Why the DEM stage took another route than asked (a linear
    // response beyond its regime falls back to dynamics); "" when none.
    const fs::path dem_summary_file = fs::path(runs[k]) / "dem" / "summary.json";  // none for LAMMPS
    run["dem_route_reason"] = fs::exists(dem_summary_file)
                                  ? compare::read_json(dem_summary_file.string()).value("route_reason", std::string())
                                  : std::string();
    run["profile"] =
        (fs::path(run_dir_name(study.key, r)) / "compare" / ("profile_" + m.comparison.plane.plane + "_dem.csv"))
            .string();
  }
  summary["sweep"] = study.key;
  summary["scene"] = study.name;
  summary["study_file"] = file;
  summary["route"] = route_name(collected ? dem::Route::dynamics : study.runs.front().scene.dem.protocol.route);
  summary["dem_source"] = collected ? "LAMMPS" : "cvd";
  return summary;
}

// Runs (or keeps) every run of the study into DIR, or with `collected`
// reads the LAMMPS dumps there, then writes DIR/study.json and DIR/study.html.
void run_study(const Study& study, const std::string& file, const fs::path& dir, int np, bool collected) {
  // Every run's dumps are checked before any is read: a missing one
  // leaves nothing written.
  if (collected)
    for (const StudyRun& r : study.runs) check_lammps_run(dir / run_dir_name(study.key, r), r.scene);
  fs::create_directories(dir);
  const std::vector<std::string> runs = run_every_run(study, dir, np, collected);
  const nlohmann::json summary = study_summary(study, file, runs, collected);
  compare::write_text_atomically((dir / "study.json").string(), summary.dump(2) + "\n");
  const int rc = run_study_page(dir);
  if (rc != 0) throw RunFailure(fmt::format("study: the chart script failed ({})", process::describe_wait_status(rc)));
  fmt::print("{}\n", (dir / "study.html").string());
}

// A list of studies (app/study_validity.hpp): every listed study parsed
// before anything runs, each then run (or listed, with --dry-run) into
// DIR/<stem> as `cvd study <stem>.toml -o DIR/<stem>` would, and the
// validity map of them all in DIR.
int run_study_list(const StudyList& list, const std::string& out, int np, bool dry_run) {
  std::vector<Study> studies;
  for (const ListedStudy& listed : list.studies) studies.push_back(parse_study(listed.file));
  const fs::path dir = out.empty() ? fs::path("study_" + fs::path(list.file).stem().string()) : fs::path(out);
  if (dry_run) {
    DryRunTotals all;
    all.seconds = study_page_seconds;  // the validity page
    for (std::size_t k = 0; k < studies.size(); ++k) {
      print_warnings(studies[k].runs.front().scene.warnings);
      const DryRunTotals t = dry_run_study(studies[k], dir / list.studies[k].stem);
      all.runs += t.runs, all.kept += t.kept, all.seconds += t.seconds;
    }
    fmt::print("studies: {} studies, {} runs ({} kept), estimated {:.3g} s in all ({:.2g} h) with the pages\n",
               studies.size(), all.runs, all.kept, all.seconds, all.seconds / 3600);
    print_estimate_note();
    return 0;
  }
  for (std::size_t k = 0; k < studies.size(); ++k) {
    print_warnings(studies[k].runs.front().scene.warnings);
    fmt::print("studies: {} ({} of {})\n", list.studies[k].file, k + 1, studies.size());
    std::cout.flush();
    run_study(studies[k], list.studies[k].file, dir / list.studies[k].stem, np, false);
  }
  fmt::print("{}\n", write_validity_map(dir, list));
  return 0;
}

bool registered = register_command(
    {"study",
     "A sweep of one scene key (e.g. load.force, contact.mu, box.n): one run per value, metrics, study.html; "
     "or a list of studies and their validity map",
     6, [](CLI::App& sub) -> std::function<int()> {
       auto file = std::make_shared<std::string>();
       auto out = std::make_shared<std::string>();
       auto np = std::make_shared<int>(1);
       auto dry_run = std::make_shared<bool>(false);
       auto lammps = std::make_shared<std::string>();
       auto collect = std::make_shared<std::string>();
       sub.add_option("study", *file,
                      "Study file (TOML: scene, sweep + values or forces, tolerance, route, fem; or studies, a list "
                      "of study files)")
           ->required();
       auto* out_option = sub.add_option("-o,--output", *out, "Study directory (default: study_<scene name>; study_<list name> for a list of studies)")
                              ->check(output_directory());
       sub.add_option("--np", *np, "MPI ranks for the FEM stages (mpirun)")->check(CLI::PositiveNumber);
       auto* dry = sub.add_flag("--dry-run", *dry_run, "Validate the study file and list its runs; run and write nothing");
       auto* export_option =
           sub.add_option("--lammps", *lammps,
                          "Write each run as a LAMMPS deck in DIR/<run> with job scripts (run_all.sh, "
                          "slurm_array.sh); run nothing")
               ->check(output_directory())
               ->excludes(dry)
               ->excludes(out_option);
       sub.add_option("--collect", *collect,
                      "Make the study (study.json, study.html) in DIR from the dumps of its LAMMPS runs "
                      "(cvd cg and the comparison on each)")
           ->check(CLI::ExistingDirectory)
           ->excludes(dry)
           ->excludes(out_option)
           ->excludes(export_option);
       return [file, out, np, dry_run, lammps, collect] {
         if (const std::optional<StudyList> list = read_study_list(*file)) {
           if (!lammps->empty() || !collect->empty())
             throw UsageError(fmt::format(
                 "{} lists studies: --lammps and --collect take a study of one sweep; export and collect each "
                 "listed study on its own",
                 *file));
           return run_study_list(*list, *out, *np, *dry_run);
         }
         const Study study = parse_study(*file);
         print_warnings(study.runs.front().scene.warnings);
         if (!lammps->empty() || !collect->empty())
           for (const StudyRun& r : study.runs)
             if (r.scene.dem.protocol.route != dem::Route::dynamics) {
               print_warning(std::string("the LAMMPS decks run the dynamics protocol; dem.route = ") +
                             route_name(r.scene.dem.protocol.route) + " is cvd's alone");
               break;
             }
         if (!lammps->empty()) {
           std::vector<ClusterRun> exported;
           for (const StudyRun& r : study.runs) exported.push_back({run_dir_name(study.key, r), r.scene});
           write_cluster_study(*lammps, study.name, exported, *np);
           for (const ClusterRun& r : exported)
             fmt::print("study: {} -> {}\n", r.name, (fs::path(*lammps) / r.name).string());
           fmt::print("study: {} LAMMPS decks; run them with {} or sbatch {} in {}, then cvd study {} --collect {}\n",
                      exported.size(), (fs::path(*lammps) / cluster_loop_script).string(), cluster_slurm_script,
                      *lammps, *file, *lammps);
           return 0;
         }
         const bool collected = !collect->empty();
         const fs::path dir = collected ? fs::path(*collect) : fs::path(out->empty() ? "study_" + study.name : *out);
         if (*dry_run) {
           dry_run_study(study, dir);
           print_estimate_note();
           return 0;
         }
         run_study(study, *file, dir, *np, collected);
         return 0;
       };
     }});

}  // namespace
}  // namespace cvd::app
