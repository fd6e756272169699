// `cvd dem SCENE -o DIR`: the DEM stage. Builds the FCC packing, settles it,
// records DIR/dem/initial.snap, loads the top particle(s) nearest the axis,
// relaxes, records DIR/dem/final.snap, and writes ParaView files and
// DIR/dem/summary.json. It writes into DIR/.dem.partial, renamed to DIR/dem
// (and DIR/scene.resolved.toml written) only when it succeeds. With
// dem.checkpoint_every > 0 it writes DIR/.dem.partial/checkpoint.bin as it
// goes; started again with the same command after being killed, it resumes
// from there and ends in the same state bit for bit.
//
// --keep-settled also writes DIR/dem/settled.bin, the engine's full state at
// the recorded settled state (the checkpoint format, shear histories
// included). --settled-from SRC starts from SRC/dem/settled.bin instead of
// settling: the response of another load or route from the very same
// settled state (bench/static/routes_vs_dynamics.py settles each box once).
// The two scenes must agree in everything the settle depends on.
#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "app/command_registry.hpp"
#include "app/errors.hpp"
#include "app/run_directory.hpp"
#include "app/scene.hpp"
#include "app/warnings.hpp"
#include "common/atomic_file.hpp"
#include "dem/checkpoint.hpp"
#include "dem/dem_output.hpp"
#include "dem/dem_stage.hpp"
#include "dem/derived.hpp"
#include "dem/engine.hpp"
#include "dem/packing.hpp"
#include "dem/snapshot_io.hpp"

namespace cvd::app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// Progress on a terminal: stage, step, kinetic energy per particle and the
// time left, estimated from the recent decay rate of the kinetic energy.
class ProgressLine {
 public:
  explicit ProgressLine(bool on) : on_(on), t0_(Clock::now()) {}
  void operator()(const dem::Progress& p) {
    if (!on_) return;
    const double now = std::chrono::duration<double>(Clock::now() - t0_).count();
    std::string eta = "?";
    if (p.stage == last_stage_ && p.ke_per_particle > 0 && last_ke_ > 0 && p.step > last_step_) {
      const double rate = (std::log(last_ke_) - std::log(p.ke_per_particle)) / double(p.step - last_step_);
      const double sec_per_step = (now - last_time_) / double(p.step - last_step_);
      if (rate > 0) {
        const double left = std::max(0.0, std::log(p.ke_per_particle / p.ke_tol) / rate);
        eta = fmt::format("{:.0f} s", left * sec_per_step);
      }
    }
    std::cerr << fmt::format("\rdem {:6s} step {:>10d}  KE/particle {:9.3e} mgd  max|F| {:9.3e} mg  left ~{:>8s}   ",
                             dem::stage_name(p.stage), p.step, p.ke_per_particle, p.max_force, eta)
              << std::flush;
    last_stage_ = p.stage;
    last_ke_ = p.ke_per_particle;
    last_step_ = p.step;
    last_time_ = now;
  }
  void finish() {
    if (on_) std::cerr << "\n";
  }

 private:
  bool on_;
  Clock::time_point t0_;
  dem::Stage last_stage_ = dem::Stage::done;
  double last_ke_ = 0, last_time_ = 0;
  std::int64_t last_step_ = 0;
};

// The scene a settled state from `src_scene` stands for when the run of
// `scene` takes it over: everything the response alone reads (the load, the
// route, the relax tolerances and limits, threads, the later stages) is the
// current scene's. Equal resolved texts mean the same settle.
void check_same_settle(const Scene& scene, const std::string& src_text, const std::string& src_path) {
  Scene probe = parse_scene_string(src_text, src_path);
  probe.source = scene.source;
  probe.name = scene.name;
  probe.cg = scene.cg;
  probe.fem = scene.fem;
  probe.compare = scene.compare;
  probe.output = scene.output;
  probe.dem.load = scene.dem.load;
  auto& p = probe.dem.protocol;
  const auto& q = scene.dem.protocol;
  p.relax_ke_tol = q.relax_ke_tol;
  p.force_tol = q.force_tol;
  p.max_steps = q.max_steps;
  p.check_every = q.check_every;
  p.checkpoint_every = q.checkpoint_every;
  p.threads = q.threads;
  p.route = q.route;
  const std::string a = resolved_scene_toml(probe), b = resolved_scene_toml(scene);
  if (a == b) return;
  std::istringstream sa(a), sb(b);
  std::string la, lb;
  while (std::getline(sa, la) && std::getline(sb, lb) && la == lb) {
  }
  throw UsageError(fmt::format("{} was settled with another scene: it has '{}' where this scene has '{}'",
                               src_path, la, lb));
}

// A saved state (checkpoint or settled.bin) whose particles are not where
// this build numbers them (an older version ordered big boxes differently)
// would put the load on the wrong particles: refused, exit 2.
void check_particle_order(const dem::Particles& sites, const dem::Particles& saved, double diameter,
                          const fs::path& path) {
  const long k = dem::first_particle_off_its_site(sites, saved, diameter);
  if (k < 0) return;
  if (saved.size() != sites.size())
    throw UsageError(fmt::format("{}: holds {} particles, the scene {}", path.string(), saved.size(), sites.size()));
  const auto ks = static_cast<std::size_t>(k);
  if (saved.radius[ks] != sites.radius[ks])
    throw UsageError(fmt::format(
        "{}: particle {} has the radius {:.17g} d, its site's sphere {:.17g} d, so the state numbers its particles "
        "otherwise than this version of cvd or was drawn with other sizes; make it again with this one",
        path.string(), k, saved.radius[ks], sites.radius[ks]));
  const double off = std::hypot(saved.x[ks] - sites.x[ks], saved.y[ks] - sites.y[ks], saved.z[ks] - sites.z[ks]);
  throw UsageError(fmt::format(
      "{}: particle {} lies {:.3g} d from its lattice site, so the state numbers its particles otherwise than "
      "this version of cvd (written by another version?); make it again with this one",
      path.string(), k, off));
}

// A checkpoint of this scene in the stage's directory (a run killed
// earlier), restored into the engine: the run resumes from it. Refused
// (exit 2) when it is unreadable, of another scene, numbers its particles
// otherwise, or the route does not resume.
bool resume_from_checkpoint(const fs::path& checkpoint_path, const fs::path& dem_dir, const std::string& resolved,
                            const dem::DemConfig& c, const dem::Particles& packing, dem::Engine& engine,
                            dem::StageStart& start) {
  if (!fs::exists(checkpoint_path)) return false;
  dem::Checkpoint ck;
  try {
    ck = dem::read_checkpoint(checkpoint_path.string());
  } catch (const std::exception& e) {
    throw UsageError(std::string(e.what()) + " (delete it to start afresh)");
  }
  if (scene_content(ck.scene) != scene_content(resolved))
    throw UsageError(checkpoint_path.string() + " belongs to another scene; delete it or use another -o DIR");
  check_particle_order(packing, ck.particles, c.particle.diameter, checkpoint_path);
  if (!dem::route_resumes(c.protocol.route))
    throw UsageError(checkpoint_path.string() + ": the " +
                     (c.protocol.route == dem::Route::linear ? "linear" : "static") +
                     " routes do not resume checkpoints; delete it");
  dem::restore_checkpoint(engine, ck);
  start.resuming = true;
  start.from = ck.stage;
  start.resumed.settle = ck.settle;
  if (start.from == dem::Stage::relax) {
    try {
      start.resumed.initial = dem::read_snapshot((dem_dir / "initial.snap").string());
    } catch (const std::exception& e) {
      throw UsageError(std::string("resuming the relax stage: ") + e.what());
    }
  }
  std::cerr << fmt::format("dem: resuming {} at step {} from {}\n", dem::stage_name(start.from), ck.step,
                           checkpoint_path.string());
  return true;
}

// Another run's settled state, SRC/dem/settled.bin, checked against this
// scene (the same settle, the same particle numbering); refused with exit 2.
dem::Checkpoint read_settled_state(const Scene& scene, const std::string& settled_from,
                                   const dem::Particles& packing) {
  const fs::path path = fs::path(settled_from) / "dem" / "settled.bin";
  dem::Checkpoint source;
  try {
    source = dem::read_checkpoint(path.string());
  } catch (const std::exception& e) {
    throw UsageError(std::string(e.what()) + " (write it with `cvd dem SCENE -o " + settled_from +
                     " --keep-settled`)");
  }
  check_same_settle(scene, source.scene, path.string());
  check_particle_order(packing, source.particles, scene.dem.particle.diameter, path);
  return source;
}

// The stage's files besides summary.json: the final snapshot (initial.snap
// is written when the settled state is recorded) and, when the scene asks,
// the ParaView particles and contact network. Returns how many it wrote,
// initial.snap counted.
int write_state_files(const fs::path& dem_dir, const dem::ProtocolResult& r, const OutputConfig& output,
                      std::uint64_t hash) {
  dem::write_snapshot((dem_dir / "final.snap").string(), r.final_state, hash);
  int files = 3;
  if (!output.vtk) return files;
  dem::write_particles_vtp((dem_dir / "particles_initial.vtp").string(), r.initial, r.initial);
  dem::write_particles_vtp((dem_dir / "particles_final.vtp").string(), r.final_state, r.initial);
  dem::write_pvd((dem_dir / "particles.pvd").string(), {{0.0, "particles_initial.vtp"}, {1.0, "particles_final.vtp"}});
  files += 3;
  if (!output.contact_network) return files;
  dem::write_contacts_vtp((dem_dir / "contacts_initial.vtp").string(), r.initial);
  dem::write_contacts_vtp((dem_dir / "contacts_final.vtp").string(), r.final_state);
  dem::write_pvd((dem_dir / "contacts.pvd").string(), {{0.0, "contacts_initial.vtp"}, {1.0, "contacts_final.vtp"}});
  return files + 3;
}

// Later stages' results of another scene would mix with this run's:
// removed when DIR's scene.resolved.toml differs from this one.
void remove_results_of_another_scene(const fs::path& dir, const std::string& resolved) {
  const fs::path scene_file = dir / "scene.resolved.toml";
  if (!fs::exists(scene_file)) return;
  std::ifstream in(scene_file);
  std::stringstream before;
  before << in.rdbuf();
  if (trimmed(scene_content(before.str())) != trimmed(scene_content(resolved)))
    for (const char* later : {"cg", "fem", "fem_lattice", "fem_fitted", "compare", "report.html"})
      fs::remove_all(dir / later);
}

// The hooks the stage calls: progress on the terminal, a checkpoint every
// dem.checkpoint_every steps, and initial.snap (plus settled.bin with
// --keep-settled) when the settled state is recorded; a checkpoint taken in
// the relax stage relies on that initial.snap.
dem::ProtocolHooks stage_hooks(const dem::DemConfig& c, const dem::Engine& engine, const std::string& resolved,
                               std::uint64_t hash, const fs::path& dem_dir, bool keep_settled, ProgressLine& progress) {
  dem::ProtocolHooks hooks;
  hooks.progress = [&progress](const dem::Progress& p) { progress(p); };
  const std::string checkpoint_path = (dem_dir / "checkpoint.bin").string();
  auto last_checkpoint = std::make_shared<std::int64_t>(engine.step_count());
  const auto every = c.protocol.checkpoint_every;
  hooks.at_check = [=, &resolved](const dem::Engine& e, dem::Stage stage, const dem::StageSummary& settle) {
    if (every <= 0 || e.step_count() - *last_checkpoint < every) return;
    dem::write_checkpoint(checkpoint_path, dem::capture_checkpoint(e, resolved, stage, settle));
    *last_checkpoint = e.step_count();
  };
  hooks.initial_recorded = [&engine, &resolved, hash, dem_dir, keep_settled](const dem::Snapshot& s,
                                                                             const dem::StageSummary& settle) {
    dem::write_snapshot((dem_dir / "initial.snap").string(), s, hash);
    if (keep_settled)
      dem::write_checkpoint((dem_dir / "settled.bin").string(),
                            dem::capture_checkpoint(engine, resolved, dem::Stage::relax, settle));
  };
  return hooks;
}

// The stage itself (dem/dem_stage.hpp), its failures turned into the
// command's: no result written, exit 1.
dem::StageResult settle_and_load_reporting(dem::Engine& engine, const dem::DemConfig& c, const dem::StageStart& start,
                                           const dem::ProtocolHooks& hooks, ProgressLine& progress) {
  const auto note = [&](const std::string& line) {
    progress.finish();
    std::cerr << line << "\n";
  };
  try {
    dem::StageResult r = dem::settle_and_load(engine, c, start, hooks, note);
    progress.finish();
    return r;
  } catch (const dem::SimulationFailure& e) {
    progress.finish();
    throw RunFailure(std::string("dem: ") + e.what() + "; no result written");
  } catch (const UsageError&) {
    throw;
  } catch (const std::runtime_error& e) {  // the linear solve refused the network
    progress.finish();
    throw RunFailure(std::string("dem: ") + e.what() + "; no result written");
  }
}

// The command: parse, refuse what must be refused before anything is
// written, run the stage, write its files and commit DIR/dem.
int run_dem(const std::string& scene_path, const std::string& out_dir, int threads_arg, bool keep_settled,
            const std::string& settled_from) {
  const Scene scene = parse_scene_file(scene_path);
  print_warnings(scene.warnings);
  const dem::DemConfig& c = scene.dem;
  const std::string resolved = resolved_scene_toml(scene);
  const std::uint64_t hash = scene_hash(scene);  // recorded in the snapshots and summary.json
  // The stage writes into DIR/.dem.partial (its checkpoints too) and
  // becomes DIR/dem only when it succeeds; nothing is written before every
  // refusal (exit 2) has had its chance.
  const fs::path dir(out_dir), dem_dir = partial_stage_directory(dir, "dem");
  const fs::path checkpoint_path = dem_dir / "checkpoint.bin";
  const dem::Particles packing = dem::fcc_packing(c);
  // Another run's settled state instead of a settle: checked before the
  // lock, which creates DIR, so that a refused source leaves no trace.
  dem::Checkpoint source;
  if (!settled_from.empty()) source = read_settled_state(scene, settled_from, packing);
  const RunDirectoryLock lock(dir);

  // 0: 1 or all cores, whichever measures faster (the result is the same).
  dem::Engine engine(c, packing, threads_arg > 0 ? threads_arg : c.protocol.threads);
  dem::StageStart start;
  const bool resuming = resume_from_checkpoint(checkpoint_path, dem_dir, resolved, c, packing, engine, start);
  if (!settled_from.empty()) {
    if (resuming)
      throw UsageError(checkpoint_path.string() + ": a run from another run's settled state does not resume; delete it");
    start.settled = &source;
    start.settled_file = (fs::path(settled_from) / "dem" / "settled.bin").string();
    start.settled_dir = fs::absolute(settled_from).lexically_normal().string();
  }

  if (!resuming) fs::remove_all(dem_dir);  // what a run killed before its first checkpoint left
  fs::create_directories(dem_dir);
  const auto d = dem::derive(c);
  const bool by_speed = engine.requested_threads() <= 0 && engine.threads() > 1;
  if (!resuming)
    fmt::print("dem: {} particles, dt = {:.6g} (t_c/dt = {:.3g}), {}{} thread(s){}\n", d.particles, d.dt,
               d.t_c_pair / d.dt, by_speed ? "1 or " : "", engine.threads(), by_speed ? " by measured speed" : "");

  ProgressLine progress(isatty(STDERR_FILENO) != 0);
  dem::StageResult r = settle_and_load_reporting(
      engine, c, start, stage_hooks(c, engine, resolved, hash, dem_dir, keep_settled, progress), progress);
  for (const auto& line : r.route_lines) fmt::print("dem: {}\n", line);

  const int files = write_state_files(dem_dir, r.states, scene.output, hash);
  r.summary.scene_hash = scene_hash_text(hash);
  dem::write_summary_json((dem_dir / "summary.json").string(), r.summary);
  fs::remove(checkpoint_path);
  remove_results_of_another_scene(dir, resolved);
  commit_stage_directory(dir, "dem");
  write_text_atomically((dir / "scene.resolved.toml").string(), resolved);

  const dem::DemSummary& s = r.summary;
  const double steps = static_cast<double>(r.states.relax.end_step);
  fmt::print("dem: settled in {} steps, relaxed in {} more; final KE/particle {:.3g} mgd, largest residual "
             "force {:.3g} mg; base carries {:.9g} mg; {:.3g} s ({:.3g} particle-steps/s); wrote {} files to {}\n",
             r.states.settle.steps, r.states.relax.steps, s.final_ke_per_particle, s.max_residual_force,
             -s.wall_force_final[0][2], s.wall_seconds, s.particles * steps / std::max(s.wall_seconds, 1e-9),
             files + 1, (dir / "dem").string());
  return 0;
}

bool registered = register_command(
    {"dem", "Run the DEM stage: settle, perturb, relax; snapshots, ParaView files, summary", 20,
     [](CLI::App& sub) -> std::function<int()> {
       auto scene_path = std::make_shared<std::string>();
       auto out = std::make_shared<std::string>();
       auto threads = std::make_shared<int>(0);
       auto keep_settled = std::make_shared<bool>(false);
       auto settled_from = std::make_shared<std::string>();
       sub.add_option("scene", *scene_path, "Scene file (TOML)")->required();
       sub.add_option("-o,--output", *out, "Run directory")->required()
           ->check(output_directory());
       sub.add_option("-j,--threads", *threads, "OpenMP threads (default: dem.threads, 0 = all cores)");
       sub.add_flag("--keep-settled", *keep_settled,
                    "Also write DIR/dem/settled.bin, the full settled state, for --settled-from");
       sub.add_option("--settled-from", *settled_from,
                      "Start from the settled state of run directory SRC (SRC/dem/settled.bin, written "
                      "with --keep-settled) instead of settling; the scenes must agree but for the load, "
                      "the route and the relax settings");
       return [scene_path, out, threads, keep_settled, settled_from] {
         try {
           return run_dem(*scene_path, *out, *threads, *keep_settled, *settled_from);
         } catch (const dem::SnapshotReadError& e) {
           throw UsageError(e.what());
         } catch (const std::runtime_error& e) {
           if (dynamic_cast<const SceneError*>(&e) || dynamic_cast<const UsageError*>(&e) ||
               dynamic_cast<const RunFailure*>(&e))
             throw;
           throw RunFailure(std::string("dem: ") + e.what());
         }
       };
     }});

}  // namespace
}  // namespace cvd::app
