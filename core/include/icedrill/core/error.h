// Error types shared by every icedrill module. Libraries throw them; the command line turns
// them into one line on stderr and an exit code (2 for bad input, 1 for internal failure).
#pragma once

#include <stdexcept>
#include <string>

namespace icedrill::core {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;
inline constexpr int kExitBadInput = 2;

// Base of all icedrill errors; carries the process exit code that the error implies.
class Error : public std::runtime_error {
 public:
  Error(const std::string& message, int exit_code)
      : std::runtime_error(message), exit_code_(exit_code) {}
  int exit_code() const { return exit_code_; }

 private:
  int exit_code_;
};

// The user gave something wrong: a file, a value, an option. The message names what is
// wrong, where (file, line, key), and what to do about it.
class InputError : public Error {
 public:
  explicit InputError(const std::string& message) : Error(message, kExitBadInput) {}
  // Composes "what, where, what to do"; empty parts are left out.
  InputError(const std::string& what, const std::string& where, const std::string& todo)
      : Error(compose(what, where, todo), kExitBadInput) {}

  static std::string compose(const std::string& what, const std::string& where,
                             const std::string& todo) {
    std::string s = what;
    if (!where.empty()) s += ", " + where;
    if (!todo.empty()) s += ", " + todo;
    return s;
  }
};

// Something icedrill itself got wrong or could not do (I/O failure, numerical breakdown).
class InternalError : public Error {
 public:
  explicit InternalError(const std::string& message) : Error(message, kExitInternal) {}
};

}  // namespace icedrill::core
