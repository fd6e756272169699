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
#include "dem/checkpoint.hpp"
#include "dem/dem_output.hpp"
#include "dem/derived.hpp"
#include "dem/engine.hpp"
#include "dem/packing.hpp"
#include "dem/protocol.hpp"
#include "dem/static/linear_route.hpp"
#include "dem/static/static_route.hpp"
#include "dem/snapshot_io.hpp"

namespace cvd::app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

void write_text_atomic(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp);
    if (!f || !(f << text) || !f.flush()) throw RunFailure("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
}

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
  const double off = std::hypot(saved.x[ks] - sites.x[ks], saved.y[ks] - sites.y[ks], saved.z[ks] - sites.z[ks]);
  throw UsageError(fmt::format(
      "{}: particle {} lies {:.3g} d from its lattice site, so the state numbers its particles otherwise than "
      "this version of cvd (written by another version?); make it again with this one",
      path.string(), k, off));
}

dem::StageNumbers numbers(const dem::StageSummary& s) {
  return {s.steps, s.end_step, s.ke_per_particle, s.max_force};
}

int run_dem(const std::string& scene_path, const std::string& out_dir, int threads_arg, bool keep_settled,
            const std::string& settled_from) {
  const Scene scene = parse_scene_file(scene_path);
  for (const auto& w : scene.warnings) std::cerr << "warning: " << w << "\n";
  const dem::DemConfig& c = scene.dem;
  const std::string resolved = resolved_scene_toml(scene);
  // The stage writes into DIR/.dem.partial (its checkpoints too) and
  // becomes DIR/dem only when it succeeds; nothing is written before every
  // refusal (exit 2) has had its chance.
  const fs::path dir(out_dir), dem_dir = partial_stage_directory(dir, "dem");
  const fs::path checkpoint_path = dem_dir / "checkpoint.bin";
  dem::Particles packing = dem::fcc_packing(c);

  // Another run's settled state instead of a settle: checked before the
  // lock, which creates DIR, so that a refused source leaves no trace.
  dem::Checkpoint source;
  const fs::path source_path = fs::path(settled_from) / "dem" / "settled.bin";
  if (!settled_from.empty()) {
    try {
      source = dem::read_checkpoint(source_path.string());
    } catch (const std::exception& e) {
      throw UsageError(std::string(e.what()) + " (write it with `cvd dem SCENE -o " + settled_from +
                       " --keep-settled`)");
    }
    check_same_settle(scene, source.scene, source_path.string());
    check_particle_order(packing, source.particles, c.particle.diameter, source_path);
  }

  const RunDirectoryLock lock(dir);
  const int threads = threads_arg > 0 ? threads_arg : c.protocol.threads;
  // 0: 1 or all cores, whichever measures faster (the result is the same).
  dem::Engine engine(c, packing, threads);
  const auto loaded = dem::loaded_particles(c.box, c.load.particles);

  // Resume from a checkpoint of the same scene.
  dem::Stage from = dem::Stage::settle;
  dem::ProtocolResult resumed;
  bool resuming = false;
  if (fs::exists(checkpoint_path)) {
    dem::Checkpoint ck;
    try {
      ck = dem::read_checkpoint(checkpoint_path.string());
    } catch (const std::exception& e) {
      throw UsageError(std::string(e.what()) + " (delete it to start afresh)");
    }
    if (scene_content(ck.scene) != scene_content(resolved))
      throw UsageError(checkpoint_path.string() +
                       " belongs to another scene; delete it or use another -o DIR");
    check_particle_order(packing, ck.particles, c.particle.diameter, checkpoint_path);
    dem::restore_checkpoint(engine, ck);
    from = ck.stage;
    resumed.settle = ck.settle;
    if (from == dem::Stage::relax) {
      try {
        resumed.initial = dem::read_snapshot((dem_dir / "initial.snap").string());
      } catch (const std::exception& e) {
        throw UsageError(std::string("resuming the relax stage: ") + e.what());
      }
    }
    resuming = true;
    std::cerr << fmt::format("dem: resuming {} at step {} from {}\n", dem::stage_name(from), ck.step,
                             checkpoint_path.string());
  }

  if (!settled_from.empty() && resuming)
    throw UsageError(checkpoint_path.string() + ": a run from another run's settled state does not resume; delete it");

  if (!resuming) fs::remove_all(dem_dir);  // what a run killed before its first checkpoint left
  fs::create_directories(dem_dir);

  const auto d = dem::derive(c);
  if (!resuming)
    fmt::print("dem: {} particles, dt = {:.6g} (t_c/dt = {:.3g}), {}{} thread(s){}\n", d.particles, d.dt,
               d.t_c_pair / d.dt, engine.requested_threads() > 0 || engine.threads() == 1 ? "" : "1 or ",
               engine.threads(), engine.requested_threads() > 0 || engine.threads() == 1 ? "" : " by measured speed");

  ProgressLine progress(isatty(STDERR_FILENO) != 0);
  dem::ProtocolHooks hooks;
  hooks.progress = [&](const dem::Progress& p) { progress(p); };
  std::int64_t last_checkpoint = engine.step_count();
  hooks.at_check = [&](const dem::Engine& e, dem::Stage stage, const dem::StageSummary& settle) {
    const auto every = c.protocol.checkpoint_every;
    if (every <= 0 || e.step_count() - last_checkpoint < every) return;
    dem::write_checkpoint(checkpoint_path.string(), dem::capture_checkpoint(e, resolved, stage, settle));
    last_checkpoint = e.step_count();
  };
  // A checkpoint taken in the relax stage relies on initial.snap, written here.
  const auto t0 = Clock::now();
  auto t_settled = t0;
  hooks.initial_recorded = [&](const dem::Snapshot& s, const dem::StageSummary& settle) {
    t_settled = Clock::now();
    dem::write_snapshot((dem_dir / "initial.snap").string(), s);
    if (keep_settled)
      dem::write_checkpoint((dem_dir / "settled.bin").string(),
                            dem::capture_checkpoint(engine, resolved, dem::Stage::relax, settle));
  };

  dem::ProtocolResult r;
  dem::LinearRouteResult linear;
  dem::StaticRouteResult statics;
  const bool linear_route = c.protocol.route == dem::Route::linear;
  const bool static_route =
      c.protocol.route == dem::Route::minimiser || c.protocol.route == dem::Route::automatic;
  try {
    if ((linear_route || static_route) && resuming)
      throw UsageError(checkpoint_path.string() + ": the " +
                       (linear_route ? "linear" : "static") + " routes do not resume checkpoints; delete it");
    const auto note = [&](const std::string& line) {
      progress.finish();
      std::cerr << line << "\n";
    };
    if (!settled_from.empty()) {
      dem::restore_checkpoint(engine, source);
      engine.setup();
      dem::ProtocolResult settled;
      settled.settle = source.settle;
      settled.initial = engine.snapshot();
      hooks.initial_recorded(settled.initial, settled.settle);
      t_settled = t0;
      if (linear_route) {
        linear = dem::linear_response_of_settled(engine, c, loaded, hooks, note, settled);
        r = linear.states;
      } else if (static_route) {
        dem::StaticRouteResult taken;
        taken.states = settled;
        dem::DemSummary::RouteStage settle_info;
        settle_info.stage = "settle";
        settle_info.method = "taken from " + source_path.string();
        taken.stages.push_back(settle_info);
        statics = dem::static_response_of_settled(engine, c, loaded, hooks, note, taken);
        r = statics.states;
      } else {
        r = dem::perturb_and_relax(engine, c, loaded, hooks, settled);
      }
    } else if (linear_route) {
      linear = dem::run_linear_route(engine, c, loaded, hooks, note);
      r = linear.states;
    } else if (static_route) {
      statics = dem::run_static_route(engine, c, loaded, hooks, note);
      r = statics.states;
    } else {
      r = dem::run_protocol(engine, c, loaded, hooks, from, resumed, resuming);
    }
  } catch (const dem::SimulationFailure& e) {
    progress.finish();
    throw RunFailure(std::string("dem: ") + e.what() + "; no result written");
  } catch (const UsageError&) {
    throw;
  } catch (const std::runtime_error& e) {  // the linear solve refused the network
    progress.finish();
    throw RunFailure(std::string("dem: ") + e.what() + "; no result written");
  }
  progress.finish();
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();

  dem::write_snapshot((dem_dir / "final.snap").string(), r.final_state);
  int files = 3;
  if (scene.output.vtk) {
    dem::write_particles_vtp((dem_dir / "particles_initial.vtp").string(), r.initial, r.initial);
    dem::write_particles_vtp((dem_dir / "particles_final.vtp").string(), r.final_state, r.initial);
    dem::write_pvd((dem_dir / "particles.pvd").string(),
                   {{0.0, "particles_initial.vtp"}, {1.0, "particles_final.vtp"}});
    files += 3;
    if (scene.output.contact_network) {
      dem::write_contacts_vtp((dem_dir / "contacts_initial.vtp").string(), r.initial);
      dem::write_contacts_vtp((dem_dir / "contacts_final.vtp").string(), r.final_state);
      dem::write_pvd((dem_dir / "contacts.pvd").string(),
                     {{0.0, "contacts_initial.vtp"}, {1.0, "contacts_final.vtp"}});
      files += 3;
    }
  }
  dem::DemSummary s;
  s.particles = static_cast<long>(r.final_state.size());
  s.threads = engine.threads();
  s.threads_by_speed = engine.requested_threads() <= 0 && engine.threads() > 1;
  s.steps_on_one_thread = engine.steps_on(1);
  s.steps_on_all_threads = engine.threads() > 1 ? engine.steps_on(engine.threads()) : 0;
  s.dt = c.protocol.dt;
  s.settle = numbers(r.settle);
  s.relax = numbers(r.relax);
  s.wall_seconds = seconds;
  s.settle_seconds = std::chrono::duration<double>(t_settled - t0).count();
  s.response_seconds = seconds - s.settle_seconds;
  if (!settled_from.empty()) s.settled_from = fs::absolute(settled_from).lexically_normal().string();
  s.final_ke_per_particle = r.relax.ke_per_particle;
  for (const auto& f : r.final_state.force)
    s.max_residual_force = std::max(s.max_residual_force, std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]));
  s.wall_force_initial = dem::wall_forces(r.initial);
  s.wall_force_final = dem::wall_forces(r.final_state);
  s.loaded = loaded;
  s.load = c.load.force;
  s.ramp_steps = c.load.ramp_steps;
  s.pair_contacts_final = static_cast<long>(r.final_state.contacts.size());
  s.wall_contacts_final = static_cast<long>(r.final_state.wall_contacts.size());
  s.resumed = resuming;
  if (linear_route) {
    s.route = "linear";
    s.linear_residual = linear.response.residual;
    s.linear_seconds = linear.solve_seconds;
    s.linear_unknowns = linear.response.dofs;
    s.linear_rounds = linear.response.active_set_rounds;
    s.linear_set_converged = linear.response.active_set_converged;
    s.linear_opened = linear.response.opened;
    s.linear_slid = linear.response.slid;
    s.linear_closed = linear.response.closed;
    s.linear_frozen = linear.response.frozen;
    s.linear_near = linear.response.candidates;
    s.linear_increments = linear.response.increments;
    s.linear_factorisations = linear.response.factorisations;
    if (!linear.fallback_reason.empty()) {
      s.linear_set_converged = false;
      s.route_reason = "linear response failed (" + linear.fallback_reason + "); fell back to damped dynamics";
      dem::DemSummary::RouteStage st;
      st.stage = "response";
      st.method = "dynamics";
      st.reason = linear.fallback_reason;
      st.fell_back = true;
      st.seconds = s.response_seconds;
      s.route_stages.push_back(st);
      fmt::print("dem: response by dynamics: {}\n", s.route_reason);
    }
  }
  if (static_route) {
    s.route = c.protocol.route == dem::Route::minimiser ? "minimiser" : "auto";
    s.route_reason = statics.reason;
    s.route_stages = statics.stages;
    for (const auto& st : statics.stages)
      fmt::print("dem: {} by {}{}{} ({:.3g} s)\n", st.stage, st.method, st.reason.empty() ? "" : ": ",
                 st.reason, st.seconds);
  }
  dem::write_summary_json((dem_dir / "summary.json").string(), s);
  fs::remove(checkpoint_path);
  // Later stages' results of another scene would mix with this run: removed.
  const fs::path scene_file = dir / "scene.resolved.toml";
  if (fs::exists(scene_file)) {
    std::ifstream in(scene_file);
    std::stringstream before;
    before << in.rdbuf();
    if (trimmed(scene_content(before.str())) != trimmed(scene_content(resolved)))
      for (const char* later : {"cg", "fem", "fem_lattice", "fem_fitted", "compare", "report.html"})
        fs::remove_all(dir / later);
  }
  commit_stage_directory(dir, "dem");
  write_text_atomic(scene_file, resolved);

  const double steps = static_cast<double>(r.relax.end_step);
  fmt::print("dem: settled in {} steps, relaxed in {} more; final KE/particle {:.3g} mgd, largest residual "
             "force {:.3g} mg; base carries {:.9g} mg; {:.3g} s ({:.3g} particle-steps/s); wrote {} files to {}\n",
             r.settle.steps, r.relax.steps, s.final_ke_per_particle, s.max_residual_force,
             -s.wall_force_final[0][2], seconds, s.particles * steps / std::max(seconds, 1e-9), files + 1,
             (dir / "dem").string());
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
