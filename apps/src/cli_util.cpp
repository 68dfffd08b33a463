#include "cli_util.h"

#include <cstdio>
#include <iostream>

#include "icedrill/core/atomic_file.h"

namespace icedrill::apps {

void write_output(const std::string& path, std::string_view content) {
  if (path.empty() || path == "-") {
    std::cout << content;
    std::cout.flush();
    return;
  }
  core::write_file_atomic(path, content);
}

void print_json(const core::Json& value) {
  std::cout << value.dump(2) << "\n";
}

void set_examples(CLI::App& app, const std::string& examples) {
  app.footer("\nExamples:\n" + examples);
}

}  // namespace icedrill::apps
