// icedrill: one binary with subcommands (design, fit, predict, simulate, ...). This file only
// assembles the registered subcommands and turns errors into one line and an exit code.
#include <algorithm>
#include <iostream>

#include <CLI/CLI.hpp>

#include "command_registry.h"
#include "icedrill/core/error.h"

namespace icedrill::apps {

std::vector<CommandEntry>& command_registry() {
  static std::vector<CommandEntry> registry;
  return registry;
}

bool register_command(std::string name, int order, CommandSetup setup) {
  command_registry().push_back({std::move(name), order, std::move(setup)});
  return true;
}

}  // namespace icedrill::apps

int main(int argc, char** argv) {
  using namespace icedrill;
  CLI::App app{
      "icedrill: will the water ice in a drilled lunar regolith sample survive?\n"
      "Design experiments, simulate auger drilling with heat (DEM), fit response surfaces,\n"
      "predict sample and bit temperatures with their phase-change margin.",
      "icedrill"};
  app.set_version_flag("--version", std::string("icedrill ") + ICEDRILL_VERSION);
  app.require_subcommand(1);
  app.footer("\nRun 'icedrill <subcommand> --help' for the options and examples of each.");

  auto& registry = apps::command_registry();
  std::sort(registry.begin(), registry.end(),
            [](const auto& a, const auto& b) { return a.order < b.order; });
  for (const auto& entry : registry) entry.setup(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "icedrill: error: " << e.what()
              << ", command line, run 'icedrill --help' or 'icedrill <subcommand> --help'\n";
    return core::kExitBadInput;
  } catch (const core::Error& e) {
    std::cerr << "icedrill: error: " << e.what() << "\n";
    return e.exit_code();
  } catch (const std::bad_alloc&) {
    std::cerr << "icedrill: error: out of memory, reduce the problem size\n";
    return core::kExitInternal;
  } catch (const std::exception& e) {
    std::cerr << "icedrill: error: internal failure: " << e.what()
              << ", please report it with the command that caused it\n";
    return core::kExitInternal;
  }
  return core::kExitOk;
}
