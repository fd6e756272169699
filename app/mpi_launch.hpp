#pragma once
// The one way an MPI program is started: FindMPI's launcher, the flags this
// launcher needs (build::mpiexec_preflags: OpenMPI's --allow-run-as-root
// --oversubscribe for OpenMPI only), then `-np N`. `cvd run --np`, the
// cluster scripts of `cvd study --lammps` and the tests use it.
#include <string>
#include <utility>
#include <vector>

#include "build_info.hpp"

namespace cvd::app {

// The flag OpenMPI's launcher wants before it starts ranks as root.
inline constexpr const char* mpi_root_flag = "--allow-run-as-root";

// The flags this launcher needs before `-np`, as words.
inline std::vector<std::string> mpi_preflags() {
  std::vector<std::string> words;
  for (const char* const* f = build::mpiexec_preflags; *f; ++f) words.emplace_back(*f);
  return words;
}

// argv of the launcher for `ranks` ranks; the program's argv follows it.
inline std::vector<std::string> mpi_launch(int ranks) {
  std::vector<std::string> a = {build::mpiexec};
  for (std::string& f : mpi_preflags()) a.push_back(std::move(f));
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

// The launcher's flags as the text of a script that runs elsewhere, as root
// or not: every flag but the root one, space-separated, and whether the
// root flag is among them (the script adds it when it runs as root).
struct ScriptLaunchFlags {
  std::string flags;
  bool root_flag = false;
};
inline ScriptLaunchFlags mpi_launch_flags_for_script() {
  ScriptLaunchFlags out;
  for (const std::string& f : mpi_preflags()) {
    if (f == mpi_root_flag) {
      out.root_flag = true;
      continue;
    }
    out.flags += (out.flags.empty() ? "" : " ") + f;
  }
  return out;
}

}  // namespace cvd::app
