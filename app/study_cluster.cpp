#include "app/study_cluster.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "app/compare_stages.hpp"
#include "app/errors.hpp"
#include "app/mpi_launch.hpp"
#include "app/study_cost.hpp"
#include "build_info.hpp"
#include "compare/run_dir_io.hpp"
#include "dem/lammps_deck.hpp"
#include "dem/lammps_dump.hpp"
#include "dem/packing.hpp"

namespace cvd::app {
namespace fs = std::filesystem;

namespace {

void write_script(const fs::path& path, const std::string& text) {
  compare::write_text_atomically(path.string(), text);
  fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                  fs::perm_options::add);
}

// The workstation's loop: each run in turn under mpirun (serial lmp for one
// rank), skipping runs already done, stopping at the first that fails.
std::string loop_script(const std::string& study_name, int ranks) {
  const std::string lmp = std::string(build::lammps).empty() ? "lmp" : build::lammps;
  const std::string mpiexec = build::mpiexec;  // FindMPI's launcher (CMakeLists.txt refuses a build without one)
  // The flags the FEM stages get (OpenMPI's launcher refuses more ranks
  // than cores, and root, unless told), the root one only when the script
  // runs as root.
  const ScriptLaunchFlags launch = mpi_launch_flags_for_script();
  std::string s;
  s += "#!/bin/sh\n";
  s += fmt::format("# The LAMMPS runs of study '{}', one after another on this machine\n", study_name);
  s += "# (written by `cvd study STUDY --lammps DIR`). Run it from anywhere:\n";
  s += "#   DIR/run_all.sh              NP ranks per run (default below), LMP, MPIEXEC\n";
  s += "# then `cvd study STUDY --collect DIR`. A run with lammps.done is not run again.\n";
  s += "set -e\n";
  s += "cd \"$(dirname \"$0\")\"\n";
  s += fmt::format("NP=\"${{NP:-{}}}\"\n", ranks);
  s += fmt::format("LMP=\"${{LMP:-{}}}\"\n", lmp);
  s += fmt::format("MPIEXEC=\"${{MPIEXEC:-{}}}\"\n", mpiexec);
  s += fmt::format("MPIEXEC_FLAGS=\"${{MPIEXEC_FLAGS-{}}}\"\n", launch.flags);
  if (launch.root_flag)
    s += fmt::format("if [ \"$(id -u)\" = 0 ]; then MPIEXEC_FLAGS=\"$MPIEXEC_FLAGS {}\"; fi\n", mpi_root_flag);
  s += "export OMP_NUM_THREADS=1\n";
  s += fmt::format("while read -r run; do\n");
  s += fmt::format("  if [ -f \"$run/{}\" ]; then echo \"$run: done before\"; continue; fi\n", cluster_done_marker);
  s += "  echo \"$run: lmp on $NP rank(s)\"\n";
  // The launcher and lmp read /dev/null: mpirun forwards its stdin to rank
  // 0, which would swallow the rest of the run list.
  s += "  if [ \"$NP\" -gt 1 ]; then\n";
  s += fmt::format("    (cd \"$run\" && $MPIEXEC $MPIEXEC_FLAGS -np \"$NP\" \"$LMP\" -in {} -log log.lammps -screen none \\\n"
                   "       < /dev/null)\n",
                   dem::lammps_input_name);
  s += "  else\n";
  s += fmt::format("    (cd \"$run\" && \"$LMP\" -in {} -log log.lammps -screen none < /dev/null)\n",
                   dem::lammps_input_name);
  s += "  fi\n";
  s += fmt::format("  touch \"$run/{}\"\n", cluster_done_marker);
  s += fmt::format("done < {}\n", cluster_run_list);
  return s;
}

// Slurm's wall-time limit for one run: ten times cvd's own estimate of the
// DEM stage on the dynamics route (LAMMPS ran 2.6x slower than cvd on two
// cores, bench/dem/RESULTS.md, and the estimate is itself a model), at
// least ten minutes.
std::string slurm_time(const std::vector<ClusterRun>& runs) {
  double longest = 0;
  for (const ClusterRun& r : runs) {
    Scene s = r.scene;
    s.dem.protocol.route = dem::Route::dynamics;
    longest = std::max(longest, estimate_run_cost(s).dem);
  }
  const long seconds = std::max(600L, static_cast<long>(std::ceil(10 * longest)));
  return fmt::format("{:02}:{:02}:{:02}", seconds / 3600, seconds / 60 % 60, seconds % 60);
}

std::string slurm_script(const std::string& study_name, const std::vector<ClusterRun>& runs, int ranks) {
  std::string s;
  s += "#!/bin/bash\n";
  s += fmt::format("#SBATCH --job-name=cvd_{}\n", study_name);
  s += fmt::format("#SBATCH --array=0-{}\n", runs.size() - 1);
  s += fmt::format("#SBATCH --ntasks={}\n", ranks);
  s += fmt::format("#SBATCH --time={}\n", slurm_time(runs));
  s += "#SBATCH --output=slurm_%A_%a.out\n";
  s += fmt::format("# The LAMMPS runs of study '{}', one array task per line of {}\n", study_name,
                   cluster_run_list);
  s += "# (written by `cvd study STUDY --lammps DIR`). Submit from DIR:\n";
  s += "#   cd DIR && sbatch slurm_array.sh      (LMP: the LAMMPS binary, default lmp)\n";
  s += "# then `cvd study STUDY --collect DIR`. The time limit is ten times cvd's estimate\n";
  s += "# of the longest run on two cores: edit it to fit the cluster.\n";
  s += "set -euo pipefail\n";
  s += "cd \"${SLURM_SUBMIT_DIR:-.}\"\n";
  s += fmt::format("run=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" {})\n", cluster_run_list);
  s += "cd \"$run\"\n";
  s += "export OMP_NUM_THREADS=1\n";
  s += fmt::format("srun \"${{LMP:-lmp}}\" -in {} -log log.lammps -screen none\n", dem::lammps_input_name);
  s += fmt::format("touch {}\n", cluster_done_marker);
  return s;
}

}  // namespace

void write_cluster_study(const fs::path& dir, const std::string& study_name, const std::vector<ClusterRun>& runs,
                         int ranks) {
  if (runs.empty()) throw UsageError("study: no runs to export");
  // Only an earlier export (its run list) may be written over.
  if (fs::exists(dir) && !fs::is_empty(dir) && !fs::exists(dir / cluster_run_list))
    throw UsageError(fmt::format("{}: not empty and not a study's LAMMPS export; give another DIR", dir.string()));
  // A collect of the earlier export made these from runs now rewritten.
  fs::remove(dir / "study.json");
  fs::remove(dir / "study.html");
  std::string list;
  for (const ClusterRun& r : runs) {
    const fs::path run_dir = dir / r.name;
    dem::LammpsDeckOptions o;
    o.kind = dem::LammpsDeckOptions::Kind::protocol;
    o.loaded = dem::loaded_particles(r.scene.dem.box, r.scene.dem.load.particles);
    // A rerun export starts its runs afresh: old dumps belong to another deck.
    fs::remove_all(run_dir);
    try {
      dem::write_lammps_deck(run_dir.string(), r.scene.dem, dem::fcc_packing(r.scene.dem), o);
    } catch (const std::exception& e) {
      throw RunFailure(e.what());
    }
    compare::write_text_atomically((run_dir / "scene.resolved.toml").string(), resolved_scene_toml(r.scene) + "\n");
    list += r.name + "\n";
  }
  compare::write_text_atomically((dir / cluster_run_list).string(), list);
  write_script(dir / cluster_loop_script, loop_script(study_name, ranks));
  write_script(dir / cluster_slurm_script, slurm_script(study_name, runs, ranks));
}

void check_lammps_run(const fs::path& run_dir, const Scene& scene) {
  for (const char* stage : {"initial", "final"})
    for (const char* what : {"atoms", "pairs", "walls"}) {
      const fs::path dump = run_dir / dem::lammps_dump_name(stage, what);
      if (!fs::is_regular_file(dump))
        throw UsageError(fmt::format("{}: missing (has the LAMMPS run of {} finished? see {})", dump.string(),
                                     (run_dir / dem::lammps_input_name).string(), (run_dir / "log.lammps").string()));
    }
  // The deck's settle and relax halt at convergence or run out at
  // dem.max_steps (the load ramp counts towards the relax); the dumps' time
  // steps say which.
  std::int64_t settled = 0, relaxed = 0;
  try {
    settled = dem::read_lammps_dump((run_dir / dem::lammps_dump_name("initial", "walls")).string()).timestep;
    relaxed = dem::read_lammps_dump((run_dir / dem::lammps_dump_name("final", "walls")).string()).timestep;
  } catch (const dem::DumpError& e) {
    throw UsageError(e.what());
  }
  const std::int64_t cap = scene.dem.protocol.max_steps;
  if (settled >= cap)
    throw RunFailure(fmt::format("{}: the LAMMPS settle ran to dem.max_steps = {} without converging",
                                 run_dir.string(), cap));
  if (relaxed - settled >= cap)
    throw RunFailure(fmt::format("{}: the LAMMPS relax ran to dem.max_steps = {} without converging",
                                 run_dir.string(), cap));
}

void collect_lammps_run(const fs::path& run_dir, const Scene& scene, int fem_ranks) {
  check_lammps_run(run_dir, scene);
  for (const char* stale : {"cg", "compare", "fem", "fem_lattice", "fem_fitted"}) fs::remove_all(run_dir / stale);
  PipelineOptions o;
  o.lammps_states = true;
  o.fem_ranks = fem_ranks;
  o.fem_variants = true;  // as `cvd study` runs them
  run_pipeline(scene, run_dir.string(), o);
}

}  // namespace cvd::app
