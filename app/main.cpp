// The `cvd` command line: dispatches to the registered subcommands and maps
// error kinds to exit status (0 ok, 2 bad input, 1 failure while running).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstring>
#include <cstdint>
#include <cstdlib>
#include <iostream>

#include "app/build_version.hpp"
#include "app/budget.hpp"
#include "app/command_registry.hpp"
#include "app/errors.hpp"
#include "build_info.hpp"
#include "process/child_process.hpp"

namespace {

// SIGINT and SIGTERM end cvd with a line saying so (only async-signal-safe
// calls here) and the shell's status 128 + n, and end the children it runs
// (process/child_process.hpp). Result files are written under temporary
// names and renamed, so none is left half-written.
extern "C" void interrupted(int sig) {
  cvd::process::end_tied_children();
  const char* what = sig == SIGINT ? "\ncvd: interrupted by SIGINT\n"
                                   : "\ncvd: terminated by SIGTERM\n";
  [[maybe_unused]] const auto n = write(STDERR_FILENO, what, std::strlen(what));
  _exit(128 + sig);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace cvd::app;
  std::signal(SIGINT, interrupted);
  std::signal(SIGTERM, interrupted);
  CLI::App cli{"cvd: continuum vs discrete. Where does classical elasticity describe the\n"
               "stress inside a confined granular packing, and where does it fail?"};
  cli.set_version_flag("--version", "cvd " + build_version());
  cli.require_subcommand(1);
  // --max-memory is accepted before or after the subcommand, and passed on
  // to the stages `cvd run` starts through the environment.
  cli.fallthrough();
  std::uint64_t max_memory = 0;
  cli.add_option("--max-memory", max_memory,
                 "Refuse a scene whose stages would need more memory than this (e.g. 4GiB; default: the "
                 "physical memory)")
      ->transform(CLI::AsSizeValue(false))
      ->envname("CVD_MAX_MEMORY");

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

  if (max_memory > 0) {
    set_memory_limit(static_cast<double>(max_memory));
    setenv("CVD_MAX_MEMORY", std::to_string(max_memory).c_str(), 1);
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
