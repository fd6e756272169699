#include "app/command_registry.hpp"

namespace cvd::app {

std::vector<Command>& command_registry() {
  static std::vector<Command> commands;
  return commands;
}

bool register_command(Command c) {
  command_registry().push_back(std::move(c));
  return true;
}

}  // namespace cvd::app
