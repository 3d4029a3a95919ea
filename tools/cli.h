// Command-line framework: a registry of subcommands (each tools/cmd_*.cpp registers one with a
// static CommandRegistrar), a strict option parser, and helpers shared by subcommands.
// Exit codes (README.md): 0 ok, 1 internal failure, 2 bad usage, 3 bad input, 130 interrupted.
#pragma once

#include "core/errors.h"

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace qc::cli {

struct OptionSpec {
  std::string name;         // long name without dashes, e.g. "target-vertices"
  std::string value_name;   // empty for flags, e.g. "N"
  std::string help;
  std::string default_text; // shown in --help, informational
};

class Args {
 public:
  /// Parses argv for one command. Unknown options, missing values and missing/extra positionals
  /// raise UsageError. "--opt=value" and "--opt value" both work; "-o" is an alias of "--output".
  Args(const std::vector<std::string>& argv, const std::vector<OptionSpec>& specs,
       int min_positional, int max_positional);

  const std::vector<std::string>& positional() const { return positional_; }
  bool flag(const std::string& name) const;
  bool has(const std::string& name) const;
  std::optional<std::string> value(const std::string& name) const;
  std::string get(const std::string& name, const std::string& fallback) const;
  /// Typed getters: throw UsageError "--name: expected ..." on malformed or out-of-range values.
  long get_int(const std::string& name, long fallback, long lo, long hi) const;
  double get_double(const std::string& name, double fallback, double lo, double hi) const;

 private:
  std::vector<std::string> positional_;
  std::map<std::string, std::string> values_;
  std::map<std::string, bool> flags_;
};

struct Command {
  std::string name;
  std::string summary;                 // one line for `quadcage --help`
  std::string usage;                   // e.g. "stats MESH [--ref REFERENCE] [--json]"
  std::string description;             // paragraph for `quadcage CMD --help`
  std::vector<OptionSpec> options;
  int min_positional = 0;
  int max_positional = 0;
  std::function<int(const Args&)> run; // returns the exit code
};

void register_command(Command command);
const std::map<std::string, Command>& commands();

struct CommandRegistrar {
  explicit CommandRegistrar(Command command) { register_command(std::move(command)); }
};

/// Help text of one command (usage, description, options).
std::string command_help(const Command& command);

/// True when stderr is a terminal (progress bars are drawn only then).
bool stderr_is_tty();

}  // namespace qc::cli
