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
//   seeds = [1, 2, 3]            # optional: a seed ensemble, each value once per seed into
//   seed_keys = ["box.vacancy_seed"]  #   <value>/seed_<s>/, every listed key set to the seed;
//                                #   study.json's ensembles: mean, sd, sem (compare/ensemble.hpp)
// A later run whose FEM scene is an earlier run's but for the force scales
// that run's FEM stages (fem/linear_scaling.hpp); a run whose resolved scene
// an earlier run of this invocation had is made of hard links to it.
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
#include <map>
#include <optional>
#include <sstream>

#include "app/build_version.hpp"
#include "app/chart_script.hpp"
#include "app/command_registry.hpp"
#include "app/compare_stages.hpp"
#include "app/errors.hpp"
#include "app/fem_box_scene.hpp"
#include "app/study_cluster.hpp"
#include "app/study_cost.hpp"
#include "app/study_validity.hpp"
#include "app/toml_section.hpp"
#include "app/warnings.hpp"
#include "build_info.hpp"
#include "compare/ensemble.hpp"
#include "compare/metrics.hpp"
#include "compare/run_dir_io.hpp"
#include "dem/derived.hpp"
#include "demo_scene.hpp"
#include "process/child_process.hpp"
#include "study_script.hpp"

namespace cvd::app {
namespace fs = std::filesystem;

namespace {

// One run of the sweep: the scene with the swept key set to one value
// (and, in a seed ensemble, every seed key to one seed).
struct StudyRun {
  Scene scene;
  std::string value_text;  // the value as TOML writes it (for names and the page)
  nlohmann::json value;    // the same for study.json
  std::optional<std::int64_t> seed;  // the seed of an ensemble's run
};

struct Study {
  std::string name;
  std::string key = "load.force";
  std::vector<StudyRun> runs;
  double tolerance = 0.05;
  bool fem = false;
  std::string route;  // empty: the scene's own
  std::vector<std::int64_t> seeds;     // a seed ensemble per value (empty: one run per value)
  std::vector<std::string> seed_keys;  // the scene keys each seed is given to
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
// `seed`: the run's seed, given to every one of `seed_keys`.
StudyRun run_of_value(const TomlSection& top, const toml::table& scene_table, const std::string& scene_source,
                      const std::string& key, const std::string& list_key, const toml::node& v,
                      const std::vector<std::string>& seed_keys = {}, std::optional<std::int64_t> seed = {}) {
  toml::table t = scene_table;
  if (!set_dotted(t, key, v)) top.fail("sweep", fmt::format("'{}' runs through a value, not a table", key));
  if (seed)
    for (const std::string& k : seed_keys) set_dotted(t, k, toml::value<std::int64_t>(*seed));
  std::ostringstream text;
  text << t;
  StudyRun r;
  r.value_text = value_text(v);
  r.seed = seed;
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

// A seed ensemble (docs/scenes.md, "Seed ensembles"): `seeds`, at least two
// distinct integers >= 0, and `seed_keys`, the dotted scene keys each seed
// is given to. A seed key is a key of the scene whose name ends in "seed"
// (box.vacancy_seed, ...) that the scene parser takes with the first seed;
// it is not the swept key.
void parse_seeds(const TomlSection& top, const toml::table& root, const toml::table& scene_table,
                 const std::string& scene_source, Study& s) {
  if (!top.has("seeds") && !top.has("seed_keys")) return;
  if (!top.has("seeds")) top.fail("seed_keys", "given without seeds: the seeds of the ensemble");
  if (!top.has("seed_keys")) top.fail("seeds", "given without seed_keys: the scene keys the seeds are given to");
  s.seeds = top.integer_list<std::int64_t>("seeds", 0);
  if (s.seeds.size() < 2) top.fail("seeds", "an ensemble needs at least two seeds");
  for (std::size_t a = 0; a < s.seeds.size(); ++a)
    for (std::size_t b = 0; b < a; ++b)
      if (s.seeds[a] == s.seeds[b]) top.fail("seeds", fmt::format("seed {} given twice", s.seeds[a]));
  if (s.key == "load.force")
    top.fail("seeds", "a force sweep settles once for all its forces; sweep the disorder with seeds instead, or "
                      "give each seed's force sweep its own study");
  const toml::array* keys = root["seed_keys"].as_array();
  if (!keys || keys->empty()) top.fail("seed_keys", "expected a list of dotted scene keys (box.vacancy_seed, ...)");
  for (const toml::node& k : *keys) {
    const std::optional<std::string> key = k.value<std::string>();
    if (!key) top.fail("seed_keys", "each entry must be a string: a dotted scene key");
    const std::string last = key->substr(key->rfind('.') == std::string::npos ? 0 : key->rfind('.') + 1);
    if (last.size() < 4 || last.compare(last.size() - 4, 4, "seed") != 0)
      top.fail("seed_keys", fmt::format("'{}' is not a seed key (a scene key whose name ends in seed, such as "
                                        "box.vacancy_seed)", *key));
    if (*key == s.key) top.fail("seed_keys", fmt::format("'{}' is the swept key", *key));
    if (std::find(s.seed_keys.begin(), s.seed_keys.end(), *key) != s.seed_keys.end())
      top.fail("seed_keys", fmt::format("'{}' given twice", *key));
    toml::table t = scene_table;
    if (!set_dotted(t, *key, toml::value<std::int64_t>(s.seeds.front())))
      top.fail("seed_keys", fmt::format("'{}' runs through a value, not a table", *key));
    std::ostringstream text;
    text << t;
    try {
      parse_scene_string(text.str(), scene_source);
    } catch (const SceneError& e) {
      std::string what = e.what();
      const std::string marker = "key '" + e.key() + "': ";
      if (const std::size_t at = what.find(marker); !e.key().empty() && at != std::string::npos)
        what = what.substr(at + marker.size());
      top.fail(what.find("unknown key") != std::string::npos ? "seed_keys" : "seeds",
               fmt::format("scene key '{}' = {}: {}", *key, s.seeds.front(), what));
    }
    s.seed_keys.push_back(*key);
  }
}

// A study file (docs/scenes.md, studies): the scene, the swept values, one
// scene per value (per seed in an ensemble), the study's own keys.
Study parse_study(const std::string& path) {
  if (!fs::is_regular_file(path)) throw UsageError(path + ": no such study file");
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw SceneError(path, static_cast<int>(e.source().begin.line), "", std::string(e.description()));
  }
  TomlSection top(path, &root, "",
                  {"scene", "forces", "sweep", "values", "tolerance", "route", "fem", "seeds", "seed_keys"});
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
  parse_seeds(top, root, scene_table, scene_source, s);
  // Each value through the scene parser: a bad key or value names the study's line.
  for (const toml::node& v : values) {
    if (s.seeds.empty()) s.runs.push_back(run_of_value(top, scene_table, scene_source, s.key, list_key, v));
    for (const std::int64_t seed : s.seeds)
      s.runs.push_back(run_of_value(top, scene_table, scene_source, s.key, list_key, v, s.seed_keys, seed));
  }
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
std::string value_dir_name(const std::string& key, const StudyRun& r) {
  if (key == "load.force") return fmt::format("force_{:g}", r.scene.dem.load.force);
  std::string name = key + "_";
  for (char& c : name)
    if (c == '.') c = '_';
  for (char c : r.value_text)
    name += std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+' ? c : '_';
  return name;
}

// The run's directory in DIR: its value's, and in an ensemble <value>/seed_<s>.
std::string run_dir_name(const std::string& key, const StudyRun& r) {
  const std::string value = value_dir_name(key, r);
  return r.seed ? (fs::path(value) / fmt::format("seed_{}", *r.seed)).string() : value;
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

// The runs already made (or to be made, in a dry run) in this invocation,
// by the content hash of their resolved scene (app/scene.hpp scene_hash):
// a later run of the same scene, in another study of a list or the same
// one, is not run again but reuses the first (reuse_run).
using RunsByScene = std::map<std::uint64_t, std::string>;

// DIR/<run> as hard links to every file of the run FROM (a copy where the
// file system does not link): the same run, complete in its own directory,
// which resume and the pages read as any other; the files are never written
// in place (every stage writes a new file and renames it), so neither run
// can change the other's. The lock file is the directory's own.
void link_run_directory(const fs::path& from, const fs::path& to) {
  fs::create_directories(to);
  for (auto it = fs::recursive_directory_iterator(from); it != fs::recursive_directory_iterator(); ++it) {
    const fs::path rel = fs::relative(it->path(), from), target = to / rel;
    if (it->is_directory()) {
      fs::create_directories(target);
    } else if (it->is_regular_file() && rel.filename() != ".cvd.lock") {
      std::error_code ec;
      fs::create_hard_link(it->path(), target, ec);
      if (ec) fs::copy_file(it->path(), target, fs::copy_options::overwrite_existing);
    }
  }
}

// "key = value", with the seed of an ensemble's run.
std::string run_label(const Study& study, const StudyRun& r) {
  return r.seed ? fmt::format("{} = {}, seed {}", study.key, r.value_text, *r.seed)
                : fmt::format("{} = {}", study.key, r.value_text);
}

// What --dry-run found for one study: its runs, those it would keep or
// reuse, and the estimated seconds of the rest with its page.
struct DryRunTotals {
  std::size_t runs = 0, kept = 0, reused = 0;
  double seconds = 0;
};

// "(K kept)", and the runs reused where there are any.
std::string kept_text(const DryRunTotals& t) {
  return t.reused ? fmt::format("({} kept, {} reused)", t.kept, t.reused) : fmt::format("({} kept)", t.kept);
}

// --dry-run: one line per run (kept, or its particles, route and estimated
// seconds per stage) and the study's total; runs nothing.
DryRunTotals dry_run_study(const Study& study, const fs::path& dir, RunsByScene& done) {
  // Runs an earlier study left that would be kept, and runs of a scene
  // listed before, cost nothing.
  DryRunTotals t;
  t.seconds = study_page_seconds;
  t.runs = study.runs.size();
  for (const StudyRun& r : study.runs) {
    const fs::path run_dir = dir / run_dir_name(study.key, r);
    const std::uint64_t hash = scene_hash(r.scene);
    std::string why;
    if (keep_run(r.scene, run_dir, &why)) {
      ++t.kept;
      done.emplace(hash, run_dir.string());
      fmt::print("study: {} -> {} (kept: {})\n", run_label(study, r), run_dir.string(), why);
      continue;
    }
    if (const auto same = done.find(hash); same != done.end()) {
      ++t.reused;
      fmt::print("study: {} -> {} (reused: the same scene as {})\n", run_label(study, r), run_dir.string(),
                 same->second);
      continue;
    }
    done.emplace(hash, run_dir.string());
    // A force sweep settles once (run_study): the later runs only respond.
    // A run whose FEM scene is the first run's but for the force scales
    // the FEM of the first.
    const bool later = &r != &study.runs.front();
    const bool fem_scaled = later && scene_hash(fem_identity(r.scene, 1)) ==
                                         scene_hash(fem_identity(study.runs.front().scene, 1));
    const RunCost c = estimate_run_cost(r.scene, !(later && study.key == "load.force"), fem_scaled);
    t.seconds += c.total();
    fmt::print(
        "study: {} -> {} ({} particles, {}, estimated {:.3g} s: dem {:.3g}, cg {:.3g}, fem {:.3g}, "
        "other {:.3g})\n",
        run_label(study, r), run_dir.string(), dem::derive(r.scene.dem).particles,
        route_name(r.scene.dem.protocol.route), c.total(), c.dem, c.cg, c.fem, c.other);
  }
  fmt::print("study: {} runs {}, estimated {:.3g} s in all ({:.2g} h) with the page\n", t.runs, kept_text(t),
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

// The ensembles of a seeded study (docs/scenes.md, "Seed ensembles"): per
// swept value its runs' metrics as mean, sd and standard error
// (compare/ensemble.hpp), and the mean DEM profile written beside its runs
// (DIR/<value>/profile_mean_<plane>_dem.csv). `runs` is study.json's runs.
nlohmann::json ensembles_of(const Study& study, const fs::path& dir, const nlohmann::json& runs) {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t first = 0; first < study.runs.size(); first += study.seeds.size()) {
    std::vector<nlohmann::json> metrics;
    std::vector<fs::path> profiles;
    nlohmann::json dirs = nlohmann::json::array();
    for (std::size_t k = first; k < first + study.seeds.size(); ++k) {
      metrics.push_back(runs[k]["metrics"]);
      profiles.push_back(dir / runs[k]["profile"].get<std::string>());
      dirs.push_back(runs[k]["dir"]);
    }
    const StudyRun& r = study.runs[first];
    const fs::path mean_profile = fs::path(value_dir_name(study.key, r)) / profiles.front().filename();
    const std::string mean_name = "profile_mean" + mean_profile.filename().string().substr(std::string("profile").size());
    try {
      compare::write_mean_profile(profiles, dir / mean_profile.parent_path() / mean_name);
    } catch (const std::runtime_error& e) {
      throw RunFailure(fmt::format("study: the ensemble of {} = {}: {}", study.key, r.value_text, e.what()));
    }
    out.push_back({{"value", r.value},
                   {"n", study.seeds.size()},
                   {"seeds", study.seeds},
                   {"seed_keys", study.seed_keys},
                   {"dirs", dirs},
                   {"metrics", compare::ensemble_of(metrics)},
                   {"profile_mean", (mean_profile.parent_path() / mean_name).string()}});
  }
  return out;
}

// Every run of the study into DIR: run, or kept when DIR holds it already
// (keep_run), or made of hard links to a run of the same scene another row
// made (`done`), or with `collected` made from the LAMMPS dumps there.
// Returns the run directories in the study's order; `reused_from` gets, by
// run, the run it reuses.
std::vector<std::string> run_every_run(const Study& study, const fs::path& dir, int np, bool collected,
                                       RunsByScene& done, std::map<std::size_t, std::string>& reused_from) {
  std::vector<std::string> runs;
  // A force sweep settles once: the force does not enter the settle, so
  // every later run starts from the first run's settled state (cvd dem
  // --settled-from, bit for bit the state it would settle to itself).
  const bool share_settle = study.key == "load.force";
  std::string settled_from;
  // The study's first run that solved its FEM stages (a kept or reused run
  // may hold stages scaled from another study's run, which are no source).
  std::string fem_source;
  const auto note_fem_source = [&](const std::string& run_dir) {
    const fs::path summary = fs::path(run_dir) / "fem" / "summary.json";
    if (!fem_source.empty() || !fs::exists(summary)) return;
    try {
      if (!compare::read_json(summary.string()).contains("scaled_from")) fem_source = run_dir;
    } catch (const compare::InputFileError&) {
      // no source: the later runs solve their own
    }
  };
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
    const std::uint64_t hash = scene_hash(r.scene);
    const bool kept = keep_run(r.scene, run_dir, &why);
    const auto same = kept ? done.end() : done.find(hash);
    const bool reused = same != done.end();
    if (reused) why = "the same scene as " + same->second + ", hard links";
    fmt::print("study: {} -> {} ({}: {})\n", run_label(study, r), run_dir, kept ? "kept" : reused ? "reused" : "runs",
               why);
    std::cout.flush();
    if (!kept) {
      // Only a run directory of this study's (or an empty one) is removed.
      if (fs::exists(run_dir) && !fs::is_empty(run_dir) && !fs::exists(fs::path(run_dir) / "scene.resolved.toml"))
        throw UsageError(fmt::format("{}: not a run directory; give another -o DIR or remove it", run_dir));
      fs::remove_all(run_dir);
    }
    if (reused) link_run_directory(same->second, run_dir);
    if (kept || reused) {
      if (share_settle && settled_from.empty() && fs::exists(fs::path(run_dir) / "dem" / "settled.bin"))
        settled_from = run_dir;
      done.emplace(hash, run_dir);
      note_fem_source(run_dir);
      reused_from[runs.size()] = reused ? same->second : "";
      runs.push_back(run_dir);
      continue;
    }
    PipelineOptions options;
    options.fem_ranks = np;
    options.fem_variants = true;  // the lattice and fitted-nu solids too: the verdict weighs them
    options.keep_settled = share_settle && settled_from.empty();
    options.settled_from = settled_from;
    // The FEM is linear in the force and blind to the DEM's protocol and
    // disorder: a run whose FEM scene is the source's but for the force (a
    // force sweep, a vacancy sweep, a seed ensemble) scales its FEM stages
    // from that run instead of solving them (fem/linear_scaling.hpp).
    options.fem_scaled_from = fem_source;
    try {
      run_pipeline(r.scene, run_dir, options);
    } catch (const RunFailure& e) {
      throw RunFailure(fmt::format("run {}: {}", run_dir_name(study.key, r), e.what()));
    }
    // A reused first run may have kept no settled state: then each settles.
    if (options.keep_settled && fs::exists(fs::path(run_dir) / "dem" / "settled.bin")) settled_from = run_dir;
    done.emplace(hash, run_dir);
    note_fem_source(run_dir);
    runs.push_back(run_dir);
  }
  return runs;
}

// DIR/study.json: the runs' metrics, verdicts, seconds and DEM profiles (a
// force sweep's linear regime, a seeded study's ensembles), read back from
// their compare/metrics.json.
nlohmann::json study_summary(const Study& study, const std::string& file, const fs::path& dir,
                             const std::vector<std::string>& runs,
                             const std::map<std::size_t, std::string>& reused_from, bool collected) {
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
    if (r.seed) run["seed"] = *r.seed;
    if (const auto from = reused_from.find(k); from != reused_from.end() && !from->second.empty())
      run["reused_from"] = from->second;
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
  if (!study.seeds.empty()) summary["ensembles"] = ensembles_of(study, dir, summary["runs"]);
  summary["sweep"] = study.key;
  summary["scene"] = study.name;
  summary["study_file"] = file;
  summary["route"] = route_name(collected ? dem::Route::dynamics : study.runs.front().scene.dem.protocol.route);
  summary["dem_source"] = collected ? "LAMMPS" : "cvd";
  return summary;
}

// Runs (or keeps) every run of the study into DIR, or with `collected`
// reads the LAMMPS dumps there, then writes DIR/study.json and DIR/study.html.
void run_study(const Study& study, const std::string& file, const fs::path& dir, int np, bool collected,
               RunsByScene& done) {
  // Every run's dumps are checked before any is read: a missing one
  // leaves nothing written.
  if (collected)
    for (const StudyRun& r : study.runs) check_lammps_run(dir / run_dir_name(study.key, r), r.scene);
  fs::create_directories(dir);
  // An earlier try's pages go first: a try that fails leaves none that
  // looks like its result (the runs it finished are kept for the next).
  for (const char* page : {"study.json", "study.html"}) fs::remove(dir / page);
  std::map<std::size_t, std::string> reused_from;  // by run: the run it reuses ("" for none)
  const std::vector<std::string> runs = run_every_run(study, dir, np, collected, done, reused_from);
  const nlohmann::json summary = study_summary(study, file, dir, runs, reused_from, collected);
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
  RunsByScene done;  // a run of a scene another row ran is reused
  if (dry_run) {
    DryRunTotals all;
    all.seconds = study_page_seconds;  // the validity page
    for (std::size_t k = 0; k < studies.size(); ++k) {
      print_warnings(studies[k].runs.front().scene.warnings);
      const DryRunTotals t = dry_run_study(studies[k], dir / list.studies[k].stem, done);
      all.runs += t.runs, all.kept += t.kept, all.reused += t.reused, all.seconds += t.seconds;
    }
    fmt::print("studies: {} studies, {} runs {}, estimated {:.3g} s in all ({:.2g} h) with the pages\n",
               studies.size(), all.runs, kept_text(all), all.seconds, all.seconds / 3600);
    print_estimate_note();
    return 0;
  }
  // A study whose run fails (a DEM stage not at rest, a solver that does
  // not converge) is named and left out; the others still run, and the
  // map says which are missing.
  StudyList finished{list.file, {}};
  std::vector<FailedStudy> failed;
  for (std::size_t k = 0; k < studies.size(); ++k) {
    print_warnings(studies[k].runs.front().scene.warnings);
    fmt::print("studies: {} ({} of {})\n", list.studies[k].file, k + 1, studies.size());
    std::cout.flush();
    try {
      run_study(studies[k], list.studies[k].file, dir / list.studies[k].stem, np, false, done);
      finished.studies.push_back(list.studies[k]);
    } catch (const RunFailure& e) {
      failed.push_back({list.studies[k], e.what()});
      fmt::print(stderr, "studies: {} failed: {}; going on with the others\n", list.studies[k].file, e.what());
    }
  }
  fmt::print("{}\n", write_validity_map(dir, finished, failed));
  if (failed.empty()) return 0;
  std::string names;
  for (const FailedStudy& f : failed) names += (names.empty() ? "" : ", ") + f.study.file;
  throw RunFailure(fmt::format("{} of {} studies failed ({}); the validity map holds the others", failed.size(),
                               studies.size(), names));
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
                      "Study file (TOML: scene, sweep + values or forces, tolerance, route, fem, seeds + seed_keys; "
                      "or studies, a list of study files)")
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
           RunsByScene done;
           dry_run_study(study, dir, done);
           print_estimate_note();
           return 0;
         }
         RunsByScene done;
         run_study(study, *file, dir, *np, collected, done);
         return 0;
       };
     }});

}  // namespace
}  // namespace cvd::app
