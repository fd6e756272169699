#pragma once
// The one way an MPI program is started: FindMPI's launcher, the flags this
// launcher needs (build::mpiexec_preflags: OpenMPI's --allow-run-as-root
// --oversubscribe for OpenMPI only), then `-np N`. `cvd run --np` and the
// tests use it.
#include <string>
#include <vector>

#include "build_info.hpp"

namespace cvd::app {

// argv of the launcher for `ranks` ranks; the program's argv follows it.
inline std::vector<std::string> mpi_launch(int ranks) {
  std::vector<std::string> a = {build::mpiexec};
  for (const char* const* f = build::mpiexec_preflags; *f; ++f) a.emplace_back(*f);
  a.insert(a.end(), {"-np", std::to_string(ranks)});
  return a;
}

// The same as one shell command prefix (words single-quoted), for tests
// that start programs through std::system.
inline std::string mpi_launch_shell(int ranks) {
  std::string s;
  for (const auto& w : mpi_launch(ranks)) s += "'" + w + "' ";
  return s;
}

}  // namespace cvd::app
