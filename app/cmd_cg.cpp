// `cvd cg DIR`: coarse-grain the two recorded states of a run (docs/model.md §6)
// and write the response fields and wall maps to DIR/cg/.
//
// Inputs: DIR/dem/initial.snap and DIR/dem/final.snap (a native run), or the
// dumps of a LAMMPS run of a `cvd lammps` deck in DIR (initial_*.dump,
// final_*.dump). The scene is DIR/scene.resolved.toml, or --scene.
// Besides the scene's grids: --points FILE (a CSV with header x,y,z) writes
// DIR/cg/points.csv, --box x0,y0,z0,x1,y1,z1 writes DIR/cg/box.csv and .vti
// (3D, at the scene's spacing). The snapshots must be of the scene given (the
// content hash they record, docs/run_directory.md); the results are written
// into DIR/.cg.partial and replace DIR/cg whole when complete, with
// DIR/cg/summary.json recording the scene's hash.
#include <fmt/format.h>
#include <nlohmann/json.hpp>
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
#include "compare/run_dir_io.hpp"
#include "dem/cg/cg_output.hpp"
#include "dem/cg/cg_stage.hpp"
#include "dem/cg/samples.hpp"
#include "dem/snapshot_io.hpp"
#if __has_include("dem/lammps_dump.hpp")
#include "dem/lammps_dump.hpp"
#define CVD_HAVE_LAMMPS_IMPORT 1
#endif

namespace cvd::app {
namespace {

namespace fs = std::filesystem;

struct States {
  dem::Snapshot initial, final_state;
  std::string source;
  fs::path initial_file, final_file;  // where each came from
};

States read_states(const fs::path& dir) {
  const fs::path ini = dir / "dem" / "initial.snap", fin = dir / "dem" / "final.snap";
  if (fs::exists(ini) || fs::exists(fin)) {
    try {
      return {dem::read_snapshot(ini.string()), dem::read_snapshot(fin.string()), "native", ini, fin};
    } catch (const dem::SnapshotReadError& e) {
      throw UsageError(e.what());
    }
  }
#ifdef CVD_HAVE_LAMMPS_IMPORT
  if (fs::exists(dir / "initial_atoms.dump") || fs::exists(dir / "final_atoms.dump")) {
    try {
      return {dem::read_lammps_stage(dir.string(), "initial"), dem::read_lammps_stage(dir.string(), "final"),
              "LAMMPS", dir / "initial_atoms.dump", dir / "final_atoms.dump"};
    } catch (const std::exception& e) {
      throw UsageError(std::string("reading the LAMMPS dumps: ") + e.what());
    }
  }
  throw UsageError(fmt::format("{}: no snapshots (dem/initial.snap, dem/final.snap) and no LAMMPS dumps "
                               "(initial_atoms.dump, ...)", dir.string()));
#else
  throw UsageError(fmt::format("{}: no snapshots (dem/initial.snap, dem/final.snap)", dir.string()));
#endif
}

// x,y,z per line after a header line naming them.
std::vector<Vec3> read_points_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UsageError(path + ": cannot open the point list");
  std::string line;
  std::getline(in, line);
  if (line.rfind("x,y,z", 0) != 0) throw UsageError(path + ":1: the header must start with x,y,z");
  std::vector<Vec3> pts;
  for (int n = 2; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    std::stringstream ss(line);
    Vec3 p{};
    char c1 = 0, c2 = 0;
    if (!(ss >> p[0] >> c1 >> p[1] >> c2 >> p[2]) || c1 != ',' || c2 != ',' || !std::isfinite(p[0]) ||
        !std::isfinite(p[1]) || !std::isfinite(p[2]))
      throw UsageError(fmt::format("{}:{}: expected three numbers x,y,z", path, n));
    pts.push_back(p);
  }
  if (pts.empty()) throw UsageError(path + ": no points");
  return pts;
}

// A field that is not finite is a numerical failure, never written as a result.
void check_finite(const cg::Fields& f, const std::string& what) {
  for (double v : f.contact)
    if (!std::isfinite(v)) throw RunFailure(what + ": the coarse-grained stress is not finite (corrupt contact data?)");
}

// The states must belong to the scene by the content hash a snapshot
// records (a LAMMPS dump or an older snapshot records none), and to one run.
void check_states_belong(const States& s, const Scene& scene, const fs::path& dir) {
  check_scene_of(s.initial_file, s.initial.scene_hash, scene, dir);
  check_scene_of(s.final_file, s.final_state.scene_hash, scene, dir);
  if (s.initial.scene_hash != s.final_state.scene_hash)
    throw UsageError(fmt::format("{} and {} come from runs of different scenes", s.initial_file.string(),
                                 s.final_file.string()));
  if (s.initial.size() != s.final_state.size())
    throw UsageError(fmt::format("{} holds {} particles, {} holds {}", s.initial_file.string(), s.initial.size(),
                                 s.final_file.string(), s.final_state.size()));
}

struct Extras {
  std::string points_file;
  std::vector<double> box;  // x0,y0,z0,x1,y1,z1 or empty
};

// Progress on a terminal only (quiet in logs): one line per piece of work,
// rewritten in place with the fraction done and the time left for it.
class CgProgress {
 public:
  explicit CgProgress(bool on) : on_(on), t0_(Clock::now()) {}
  void piece(const std::string& what) {
    if (!on_) return;
    piece_ = fmt::format("cg [{:6.1f} s] {}", since(t0_), what);
    piece_start_ = last_shown_ = Clock::now();
    std::cerr << (line_open_ ? "\n" : "") << piece_ << std::flush;
    line_open_ = true;
  }
  void fraction(double f) {
    if (!on_ || !(f > 0) || since(last_shown_) < 0.25) return;
    last_shown_ = Clock::now();
    const double left = since(piece_start_) * (1 - f) / f;
    std::cerr << fmt::format("\r{}: {:3.0f}%, {:.0f} s left   ", piece_, 100 * f, left) << std::flush;
  }
  void finish() {
    if (line_open_) std::cerr << "\n" << std::flush;
    line_open_ = false;
  }

 private:
  using Clock = std::chrono::steady_clock;
  static double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
  bool on_;
  Clock::time_point t0_, piece_start_, last_shown_;
  std::string piece_;
  bool line_open_ = false;
};

// The samples asked for on the command line: a point list (points.csv) and
// a box of grid points (box.csv, box.vti). Returns the files written.
int write_extra_samples(const fs::path& out, const States& s, const Scene& scene, const std::vector<Vec3>& points,
                        const std::vector<double>& box_corners, CgProgress& progress) {
  int files = 0;
  cg::CgOptions opt = cg::options_of(scene.cg);
  opt.on_fraction = [&progress](double f) { progress.fraction(f); };
  if (!points.empty()) {
    progress.piece("point list (" + std::to_string(points.size()) + " points)");
    const auto samples = cg::Samples::of(points);
    const cg::Fields ini = cg::coarse_grain(s.initial, samples, opt), fin = cg::coarse_grain(s.final_state, samples, opt);
    check_finite(fin, "points");
    cg::write_field_csv((out / "points.csv").string(), points, cg::response(fin, ini));
    ++files;
  }
  if (!box_corners.empty()) {
    const cg::Lattice box = cg::box_lattice({box_corners[0], box_corners[1], box_corners[2]},
                                            {box_corners[3], box_corners[4], box_corners[5]}, scene.cg.spacing);
    progress.piece("box (" + std::to_string(box.size()) + " points)");
    const auto samples = cg::Samples::of(box);
    const cg::Fields ini = cg::coarse_grain(s.initial, samples, opt), fin = cg::coarse_grain(s.final_state, samples, opt);
    check_finite(fin, "box");
    std::vector<Vec3> pts(box.size());
    for (std::size_t k = 0; k < box.size(); ++k) pts[k] = box.point(k);
    cg::write_field_csv((out / "box.csv").string(), pts, cg::response(fin, ini));
    ++files;
    if (scene.output.vtk) {
      cg::write_field_vti((out / "box.vti").string(), box, ini, fin);
      ++files;
    }
  }
  return files;
}

// The command: read the scene and the two states, coarse-grain them
// (dem/cg/cg_stage.hpp), write DIR/cg.
int run_cg(const std::string& dir_arg, const std::string& scene_arg, const std::vector<double>& sweep,
           int threads, const Extras& extra) {
  const fs::path dir(dir_arg);
  if (!fs::is_directory(dir)) throw UsageError(dir_arg + ": not a directory");
  const RunDirectoryLock lock(dir);
  const fs::path scene_path = scene_arg.empty() ? dir / "scene.resolved.toml" : fs::path(scene_arg);
  if (!fs::exists(scene_path))
    throw UsageError(fmt::format("{}: no scene (give --scene SCENE for a directory without scene.resolved.toml)",
                                 scene_path.string()));
  const Scene given = parse_scene_file(scene_path.string());
  // The command-line overrides change no result the later stages read
  // (the plateau check's widths, threads): the given scene's hash stands.
  Scene scene = given;
  if (!sweep.empty()) scene.cg.omega_sweep = sweep;
  if (threads > 0) scene.cg.threads = threads;
  std::vector<Vec3> points;
  if (!extra.points_file.empty()) points = read_points_csv(extra.points_file);
  if (!extra.box.empty()) {
    if (extra.box.size() != 6) throw UsageError("--box takes six numbers x0,y0,z0,x1,y1,z1");
    for (int a = 0; a < 3; ++a)
      if (!(extra.box[3 + a] >= extra.box[a])) throw UsageError("--box: need x1 >= x0, y1 >= y0, z1 >= z0");
  }
  const States s = read_states(dir);
  check_states_belong(s, given, dir);

  const auto t0 = std::chrono::steady_clock::now();
  CgProgress progress(isatty(STDERR_FILENO) != 0);
  const auto piece = [&progress](const std::string& what) { progress.piece(what); };
  const auto fraction = [&progress](double f) { progress.fraction(f); };
  const cg::StageResult r = cg::run_stage(s.initial, s.final_state, scene.cg, scene.dem, piece, fraction);

  // Written into DIR/.cg.partial, which replaces DIR/cg only when complete.
  StageDirectory stage(dir, "cg");
  const fs::path& out = stage.path();
  progress.piece("writing " + (dir / "cg").string());
  int files = 0;
  for (const auto& g : r.grids) {
    check_finite(g.initial, g.grid.name);
    check_finite(g.final_state, g.grid.name);
    cg::write_field_csv((out / (g.grid.name + ".csv")).string(), g.grid, cg::response(g.final_state, g.initial));
    ++files;
    if (scene.output.vtk) {
      cg::write_field_vti((out / (g.grid.name + ".vti")).string(), cg::lattice_of(g.grid), g.initial, g.final_state);
      ++files;
    }
  }
  for (const auto& w : r.walls) {
    const std::string stem = w.final_state.wall == 0 ? "base" : w.final_state.grid.name;
    cg::write_wall_csv((out / (stem + "_force.csv")).string(), cg::response(w.final_state, w.initial));
    ++files;
    if (scene.output.vtk) {
      cg::write_wall_vti((out / (stem + "_force.vti")).string(), w.initial, w.final_state);
      ++files;
    }
  }
  files += write_extra_samples(out, s, scene, points, extra.box, progress);
  if (!r.sweep.empty()) {
    cg::write_omega_sweep_csv((out / "omega_sweep.csv").string(), r.sweep);
    ++files;
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const nlohmann::json summary = {{"scene_hash", scene_hash_text(scene_hash(given))},
                                  {"states", s.source},
                                  {"particles", s.final_state.size()},
                                  {"pair_contacts_final", s.final_state.contacts.size()},
                                  {"wall_contacts_final", s.final_state.wall_contacts.size()},
                                  {"seconds", secs}};
  compare::write_text_atomically((out / "summary.json").string(), summary.dump(2) + "\n");
  ++files;
  stage.commit();
  progress.finish();
  fmt::print("cg: {} states, {} particles, {} + {} contacts; wrote {} files to {} in {:.2f} s\n", s.source,
             s.final_state.size(), s.final_state.contacts.size(), s.final_state.wall_contacts.size(), files,
             (dir / "cg").string(), secs);
  return 0;
}

bool registered = register_command(
    {"cg", "Coarse-grain a run's initial and final states into stress fields and wall maps", 30,
     [](CLI::App& sub) -> std::function<int()> {
       auto dir = std::make_shared<std::string>();
       auto scene = std::make_shared<std::string>();
       auto sweep = std::make_shared<std::vector<double>>();
       auto threads = std::make_shared<int>(0);
       auto extra = std::make_shared<Extras>();
       sub.add_option("dir", *dir, "Run directory (DIR/dem/*.snap) or LAMMPS run of a `cvd lammps` deck")
           ->required();
       sub.add_option("--scene", *scene, "Scene file (default DIR/scene.resolved.toml)");
       sub.add_option("--omega-sweep", *sweep,
                      "Kernel widths [d] for the plateau check (overrides cg.omega_sweep); writes omega_sweep.csv")
           ->delimiter(',')
           ->check(CLI::PositiveNumber);
       sub.add_option("--threads", *threads, "OpenMP threads (default: cg.threads, 0 = all cores)")
           ->check(CLI::NonNegativeNumber);
       sub.add_option("--points", extra->points_file, "Also evaluate at these points (CSV x,y,z); writes points.csv");
       sub.add_option("--box", extra->box, "Also evaluate on the 3D box x0,y0,z0,x1,y1,z1; writes box.csv, box.vti")
           ->delimiter(',')
           ->expected(6);
       return [=] { return run_cg(*dir, *scene, *sweep, *threads, *extra); };
     }});

}  // namespace
}  // namespace cvd::app
