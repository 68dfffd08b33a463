// How subcommands join the `icedrill` binary: a command file defines a setup function that
// adds its CLI11 subcommand, and registers it with one line:
//   ICEDRILL_COMMAND(design, 10, setup_design_command);
// The number orders the subcommands in `icedrill --help`.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace icedrill::apps {

using CommandSetup = std::function<void(CLI::App& root)>;

struct CommandEntry {
  std::string name;
  int order;
  CommandSetup setup;
};

std::vector<CommandEntry>& command_registry();
bool register_command(std::string name, int order, CommandSetup setup);

}  // namespace icedrill::apps

#define ICEDRILL_COMMAND(name, order, fn)                         \
  [[maybe_unused]] static const bool icedrill_registered_##name = \
      ::icedrill::apps::register_command(#name, order, fn)
