// Runs the icedrill binary from a test and captures exit code, stdout and stderr, so that
// command-line contracts (exit code 2, one error line, no output file) are tested for real.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

namespace icedrill::testing {

struct CliResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The folders temp_dir made in this test process, removed when the process ends;
// ICEDRILL_KEEP_TEST_DIRS=1 keeps them for a look after a failure.
class TempDirs {
 public:
  void add(const std::filesystem::path& dir) { dirs_.push_back(dir); }
  ~TempDirs() {
    if (std::getenv("ICEDRILL_KEEP_TEST_DIRS") != nullptr) return;
    std::error_code ec;
    for (const auto& d : dirs_) std::filesystem::remove_all(d, ec);
  }

 private:
  std::vector<std::filesystem::path> dirs_;
};

inline TempDirs& temp_dirs() {
  static TempDirs dirs;
  return dirs;
}

// A fresh, empty temporary folder for one test (removed when the test process ends).
inline std::filesystem::path temp_dir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() /
             ("icedrill-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  temp_dirs().add(dir);
  return dir;
}

// A string as one single-quoted shell word (the paths here hold no quote).
inline std::string shell_word(const std::string& s) {
  std::string q(1, '\'');
  q += s;
  q += '\'';
  return q;
}

// Runs a shell command line with `stdin_text` on its standard input and captures exit code,
// stdout and stderr.
inline CliResult run_command(const std::string& command, const std::string& stdin_text = "") {
  static int counter = 0;
  auto dir = std::filesystem::temp_directory_path() /
             ("icedrill-cli-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  std::filesystem::create_directories(dir);
  const auto out = dir / "out", err = dir / "err", in = dir / "in";
  {
    std::ofstream f(in);
    f << stdin_text;
  }
  std::string cmd = command;
  cmd += " <" + shell_word(in.string());
  cmd += " >" + shell_word(out.string());
  cmd += " 2>" + shell_word(err.string());
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  std::filesystem::remove_all(dir);
  return r;
}

// `args` is appended to the binary's path as shell words (quote them yourself).
inline CliResult run_cli(const std::string& args, const std::string& stdin_text = "") {
  std::string cmd = shell_word(ICEDRILL_BIN);
  cmd += ' ';
  cmd += args;
  return run_command(cmd, stdin_text);
}

// Whether python3 is on PATH (scripts/install-deps.sh installs it with the peers).
inline bool have_python3() {
  return std::system("command -v python3 > /dev/null 2>&1") == 0;
}

// Runs one of the repository's Python scripts (path relative to the source tree) with `args`
// appended as shell words (quote them yourself).
inline CliResult run_python(const std::string& script, const std::string& args) {
  std::string cmd = "python3 ";
  cmd += shell_word(std::string(ICEDRILL_SOURCE_DIR) + "/" + script);
  cmd += ' ';
  cmd += args;
  return run_command(cmd);
}

// Counts the lines of a string (a trailing newline does not start a new line).
inline int line_count(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  if (!s.empty() && s.back() != '\n') ++n;
  return n;
}

inline std::string source_path(const std::string& rel) {
  return std::string(ICEDRILL_SOURCE_DIR) + "/" + rel;
}

}  // namespace icedrill::testing
