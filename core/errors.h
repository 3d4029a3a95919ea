// Error types. Library code throws; only tools/ turns exceptions into exit codes:
//   InputError -> 3 (bad input file), UsageError -> 2 (bad command line), anything else -> 1.
#pragma once

#include <stdexcept>
#include <string>

namespace qc {

/// Bad input data. what() is "FILE:LINE: message" when a file and line are known
/// (line 0 = no line, e.g. binary files: "FILE: message").
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& msg) : std::runtime_error(msg) {}
  InputError(const std::string& file, long line, const std::string& msg)
      : std::runtime_error(format(file, line, msg)) {}
  static std::string format(const std::string& file, long line, const std::string& msg) {
    if (file.empty()) return msg;
    if (line > 0) return file + ":" + std::to_string(line) + ": " + msg;
    return file + ": " + msg;
  }
};

/// Bad usage of the command line or of an API (invalid option value).
class UsageError : public std::runtime_error {
 public:
  explicit UsageError(const std::string& msg) : std::runtime_error(msg) {}
};

/// Thrown when the user interrupts (SIGINT/SIGTERM) a long computation; exit 130.
class Interrupted : public std::runtime_error {
 public:
  Interrupted() : std::runtime_error("interrupted") {}
};

}  // namespace qc
