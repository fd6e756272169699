#pragma once
// Subcommands register themselves here (one file each, app/cmd_*.cpp), so
// adding a stage means adding a file, not editing main.
#include <CLI/CLI.hpp>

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

std::vector<Command>& command_registry();
bool register_command(Command c);

}  // namespace cvd::app
