// quadcage: entry point. Dispatches to the registered subcommands and is the only place that
// turns exceptions into exit codes: InputError 3, UsageError 2, Interrupted 130, others 1.
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/progress.h"
#include "tools/cli.h"

#include <csignal>
#include <cstring>
#include <iostream>
#include <new>
#include <unistd.h>

namespace {

void on_signal(int sig) {
  // First signal: ask the computation to stop at the next check (it unwinds, temporaries are
  // removed by their destructors). Second signal: remove temporaries and leave at once.
  if (qc::interrupt_flag().exchange(true)) {
    qc::remove_all_pending_temporaries();
    ::_exit(128 + sig);
  }
}

void print_main_help() {
  std::cout << "quadcage " << QC_VERSION
            << ": feature-aligned quad-dominant remeshing (Lai, Kobbelt & Hu 2010),\n"
               "T-vertex-aware Catmull-Clark subdivision and glTF export.\n\n"
               "usage: quadcage COMMAND [OPTIONS]   (quadcage COMMAND --help for details)\n\ncommands:\n";
  size_t w = 0;
  for (const auto& [name, c] : qc::cli::commands()) w = std::max(w, name.size());
  for (const auto& [name, c] : qc::cli::commands())
    std::cout << "  " << name << std::string(w - name.size() + 2, ' ') << c.summary << "\n";
  std::cout << "\nexit codes: 0 success, 1 internal failure, 2 bad usage, 3 bad input, 130 interrupted\n";
}

}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    print_main_help();
    return 2;
  }
  if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    print_main_help();
    return 0;
  }
  if (args[0] == "--version") {
    std::cout << "quadcage " << QC_VERSION << "\n";
    return 0;
  }
  const auto& cmds = qc::cli::commands();
  auto it = cmds.find(args[0]);
  if (it == cmds.end()) {
    std::cerr << "error: unknown command '" << args[0] << "' (see quadcage --help)\n";
    return 2;
  }
  const qc::cli::Command& cmd = it->second;
  std::vector<std::string> rest(args.begin() + 1, args.end());
  for (const auto& a : rest)
    if (a == "--help" || a == "-h") {
      std::cout << qc::cli::command_help(cmd);
      return 0;
    }
  try {
    qc::cli::Args parsed(rest, cmd.options, cmd.min_positional, cmd.max_positional);
    return cmd.run(parsed);
  } catch (const qc::UsageError& e) {
    std::cerr << "error: " << e.what() << "\nusage: quadcage " << cmd.usage << "  (quadcage " << cmd.name
              << " --help)\n";
    return 2;
  } catch (const qc::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 3;
  } catch (const qc::Interrupted&) {
    std::cerr << "error: interrupted; no output written\n";
    return 130;
  } catch (const std::bad_alloc&) {
    std::cerr << "error: out of memory (try a smaller target or --max-faces)\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "error: internal: " << e.what() << "\n";
    return 1;
  }
}
