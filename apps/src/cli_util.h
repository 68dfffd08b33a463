// Small helpers shared by the subcommands: output files (atomic, or '-' for stdout), the
// standard footer of examples in --help, and JSON printing.
#pragma once

#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

#include "icedrill/core/json_io.h"

namespace icedrill::apps {

// Writes `content` to `path` atomically; "-" or "" means stdout.
void write_output(const std::string& path, std::string_view content);
// Prints a JSON value to stdout, indented, with a trailing newline.
void print_json(const core::Json& value);
// Adds an "Examples:" block to a subcommand's --help.
void set_examples(CLI::App& app, const std::string& examples);

}  // namespace icedrill::apps
