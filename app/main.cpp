// The `cvd` command line: dispatches to the registered subcommands and maps
// error kinds to exit status (0 ok, 2 bad input, 1 failure while running).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <iostream>

#include "app/command_registry.hpp"
#include "app/errors.hpp"
#include "build_info.hpp"

int main(int argc, char** argv) {
  using namespace cvd::app;
  CLI::App cli{"cvd: continuum vs discrete. Where does classical elasticity describe the\n"
               "stress inside a confined granular packing, and where does it fail?"};
  cli.set_version_flag("--version", std::string("cvd ") + cvd::build::version);
  cli.require_subcommand(1);

  auto commands = command_registry();
  std::sort(commands.begin(), commands.end(),
            [](const Command& a, const Command& b) { return a.order < b.order; });
  std::function<int()> action;
  for (const auto& c : commands) {
    CLI::App* sub = cli.add_subcommand(c.name, c.summary);
    auto run = c.setup(*sub);
    sub->callback([&action, run] { action = run; });
  }

  try {
    cli.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return cli.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return cli.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return cli.exit(e);
  } catch (const CLI::ParseError& e) {
    cli.exit(e);
    return 2;
  }

  try {
    return action ? action() : 2;
  } catch (const SceneError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const UsageError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const RunFailure& e) {
    std::cerr << "failed: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "failed: " << e.what() << "\n";
    return 1;
  }
}
