#pragma once
// A study scaled out to a cluster (`cvd study STUDY --lammps DIR` and
// `--collect DIR`, docs/cluster.md): each run of the study becomes a LAMMPS
// deck of its scene (dem/lammps_deck.hpp, as `cvd lammps` writes it) in
// DIR/<run>, with job scripts that run them all (a Slurm array, a plain
// mpirun loop); the collect then takes each run's dumps through `cvd cg` and
// the comparison (run_pipeline without its DEM stage) so that the study's
// page is made as for a study cvd ran itself.
#include <filesystem>
#include <string>
#include <vector>

#include "app/scene.hpp"

namespace cvd::app {

struct ClusterRun {
  std::string name;  // the run directory's name inside DIR (as `cvd study` names it)
  Scene scene;
};

// File names inside DIR.
inline constexpr const char* cluster_run_list = "runs.txt";         // one run directory per line
inline constexpr const char* cluster_loop_script = "run_all.sh";    // the workstation's loop
inline constexpr const char* cluster_slurm_script = "slurm_array.sh";
inline constexpr const char* cluster_done_marker = "lammps.done";   // written after lmp succeeded

// Writes DIR/<run>/{in.cvd, data.cvd, scene.resolved.toml} for every run,
// DIR/runs.txt and the two scripts (executable); `ranks` MPI ranks per run
// by default. UsageError when DIR holds files other than an earlier export's.
void write_cluster_study(const std::filesystem::path& dir, const std::string& study_name,
                         const std::vector<ClusterRun>& runs, int ranks);

// The six dumps of a LAMMPS run of the deck in run_dir (initial and final
// atoms, pairs, walls): UsageError naming the first missing one; RunFailure
// when the dumps show that a stage stopped at dem.max_steps (the deck's halt
// lets LAMMPS go on where cvd fails, so the collect refuses it here).
void check_lammps_run(const std::filesystem::path& run_dir, const Scene& scene);

// `cvd cg` and `cvd compare` (and the FEM stages when the scene asks for
// them) on the LAMMPS run in run_dir, its earlier cg/ and compare/ removed
// first so that they always belong to the dumps there.
void collect_lammps_run(const std::filesystem::path& run_dir, const Scene& scene, int fem_ranks);

}  // namespace cvd::app
