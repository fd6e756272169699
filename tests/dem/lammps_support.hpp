#pragma once
// Running Debian's lmp on a deck written by dem/lammps_deck in a fresh
// temporary directory, for the tests that compare cvd with LAMMPS.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "app/mpi_launch.hpp"
#include "dem/lammps_deck.hpp"

namespace cvd::dem::testing {

inline std::string fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("cvd_dem_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

// Runs the deck in dir with `ranks` MPI ranks (1: serial). Returns lmp's status.
inline int run_lammps(const std::string& dir, int ranks = 1) {
  std::string cmd = "cd '" + dir + "' && OMP_NUM_THREADS=1 ";
  if (ranks > 1) cmd += app::mpi_launch_shell(ranks);
  cmd += std::string("timeout 300 ") + CVD_LAMMPS +
         " -in in.cvd -log log.lammps -screen none > lmp.out 2>&1";
  return std::system(cmd.c_str());
}

inline bool have_lammps() { return std::string(CVD_LAMMPS).size() > 0 &&
                                   std::string(CVD_LAMMPS).find("NOTFOUND") == std::string::npos; }

}  // namespace cvd::dem::testing
