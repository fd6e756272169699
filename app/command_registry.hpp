#pragma once
// Subcommands register themselves here (one file each, app/cmd_*.cpp), so
// adding a stage means adding a file, not editing main.
#include <CLI/CLI.hpp>

#include <filesystem>

#include <functional>
#include <string>
#include <vector>

namespace cvd::app {

struct Command {
  std::string name;
  std::string summary;
  int order;  // position in `cvd --help`
  // Adds options to the subcommand and returns the action to run.
  std::function<std::function<int()>(CLI::App&)> setup;
};

// The check of every -o DIR option: DIR may be absent (it is created) or a
// directory; a regular file there or in its path is bad input (exit 2, in
// every subcommand alike).
inline CLI::Validator output_directory() {
  return CLI::Validator(
      [](std::string& path) -> std::string {
        // DIR itself, or the nearest part of it that exists, must be a directory.
        std::error_code ec;
        for (std::filesystem::path p(path); !p.empty(); p = p.parent_path()) {
          if (!std::filesystem::exists(p, ec)) {
            if (p == p.parent_path()) break;
            continue;
          }
          if (!std::filesystem::is_directory(p, ec))
            return p.string() + ": exists and is not a directory (-o takes a run directory)";
          break;
        }
        return "";
      },
      "DIR");
}

std::vector<Command>& command_registry();
bool register_command(Command c);

}  // namespace cvd::app
