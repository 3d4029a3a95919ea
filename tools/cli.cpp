#include "tools/cli.h"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace qc::cli {

namespace {
std::map<std::string, Command>& registry() {
  static std::map<std::string, Command> r;
  return r;
}
const OptionSpec* find_spec(const std::vector<OptionSpec>& specs, const std::string& name) {
  for (const auto& s : specs)
    if (s.name == name) return &s;
  return nullptr;
}
}  // namespace

void register_command(Command command) { registry()[command.name] = std::move(command); }
const std::map<std::string, Command>& commands() { return registry(); }

Args::Args(const std::vector<std::string>& argv, const std::vector<OptionSpec>& specs,
           int min_positional, int max_positional) {
  bool only_positional = false;
  for (size_t i = 0; i < argv.size(); ++i) {
    std::string a = argv[i];
    if (only_positional || a.size() < 2 || a[0] != '-' || a == "-") {
      positional_.push_back(a);
      continue;
    }
    if (a == "--") {
      only_positional = true;
      continue;
    }
    std::string name, inline_value;
    bool has_inline = false;
    if (a.rfind("--", 0) == 0) {
      name = a.substr(2);
      auto eq = name.find('=');
      if (eq != std::string::npos) {
        inline_value = name.substr(eq + 1);
        name = name.substr(0, eq);
        has_inline = true;
      }
    } else if (a == "-o") {
      name = "output";
    } else if (a == "-j") {
      name = "jobs";
    } else if (a == "-q") {
      name = "quiet";
    } else {
      throw UsageError("unknown option '" + a + "'");
    }
    const OptionSpec* spec = find_spec(specs, name);
    if (!spec) throw UsageError("unknown option '--" + name + "'");
    if (spec->value_name.empty()) {
      if (has_inline) throw UsageError("option '--" + name + "' takes no value");
      flags_[name] = true;
    } else {
      if (has_inline) {
        values_[name] = inline_value;
      } else {
        if (i + 1 >= argv.size()) throw UsageError("option '--" + name + "' needs a value (" + spec->value_name + ")");
        values_[name] = argv[++i];
      }
    }
  }
  if (static_cast<int>(positional_.size()) < min_positional)
    throw UsageError(min_positional == 1 ? "missing input file" : "missing arguments");
  if (max_positional >= 0 && static_cast<int>(positional_.size()) > max_positional)
    throw UsageError("unexpected argument '" + positional_[max_positional] + "'");
}

bool Args::flag(const std::string& name) const { return flags_.count(name) > 0; }
bool Args::has(const std::string& name) const { return values_.count(name) > 0 || flags_.count(name) > 0; }
std::optional<std::string> Args::value(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}
std::string Args::get(const std::string& name, const std::string& fallback) const {
  auto v = value(name);
  return v ? *v : fallback;
}

long Args::get_int(const std::string& name, long fallback, long lo, long hi) const {
  auto v = value(name);
  if (!v) return fallback;
  errno = 0;
  char* end = nullptr;
  long x = std::strtol(v->c_str(), &end, 10);
  if (v->empty() || *end != '\0' || errno == ERANGE)
    throw UsageError("--" + name + ": expected an integer, got '" + *v + "'");
  if (x < lo || x > hi)
    throw UsageError("--" + name + ": " + *v + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return x;
}

double Args::get_double(const std::string& name, double fallback, double lo, double hi) const {
  auto v = value(name);
  if (!v) return fallback;
  char* end = nullptr;
  double x = std::strtod(v->c_str(), &end);
  if (v->empty() || *end != '\0' || !std::isfinite(x))
    throw UsageError("--" + name + ": expected a number, got '" + *v + "'");
  if (x < lo || x > hi) {
    std::ostringstream os;
    os << "--" << name << ": " << *v << " is out of range [" << lo << ", " << hi << "]";
    throw UsageError(os.str());
  }
  return x;
}

std::string command_help(const Command& c) {
  std::ostringstream os;
  os << "usage: quadcage " << c.usage << "\n\n" << c.summary << "\n";
  if (!c.description.empty()) os << "\n" << c.description << "\n";
  os << "\noptions:\n";
  size_t w = 6;
  for (const auto& o : c.options) w = std::max(w, o.name.size() + (o.value_name.empty() ? 0 : o.value_name.size() + 1));
  for (const auto& o : c.options) {
    std::string left = o.name + (o.value_name.empty() ? "" : " " + o.value_name);
    os << "  --" << left << std::string(w - left.size() + 2, ' ') << o.help;
    if (!o.default_text.empty()) os << " (default: " << o.default_text << ")";
    os << "\n";
  }
  os << "  --help" << std::string(w - 4 + 2, ' ') << "show this help\n";
  return os.str();
}

bool stderr_is_tty() { return ::isatty(2) != 0; }

}  // namespace qc::cli
