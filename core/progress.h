// Progress reporting interface. The library calls it; it is silent by default (nullptr or the base
// class). The CLI renders it on a terminal (tools/progress_bar.h). Long loops also call
// check_interrupt() so that SIGINT/SIGTERM stop the work cleanly (qc::Interrupted).
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

namespace qc {

class Progress {
 public:
  virtual ~Progress() = default;
  /// A new stage starts; total = number of steps (0 if unknown).
  virtual void stage(const std::string& /*name*/, std::int64_t /*total*/) {}
  /// n more steps of the current stage are done.
  virtual void advance(std::int64_t /*n*/ = 1) {}
  /// Free-form detail for the current stage (e.g. "iter 12 aligned 93%").
  virtual void detail(const std::string& /*text*/) {}
};

/// Helpers that accept a null pointer.
inline void progress_stage(Progress* p, const std::string& name, std::int64_t total) {
  if (p) p->stage(name, total);
}
inline void progress_advance(Progress* p, std::int64_t n = 1) {
  if (p) p->advance(n);
}

/// Set by the CLI's signal handler; polled by long computations.
std::atomic<bool>& interrupt_flag();
/// Throws qc::Interrupted when interrupt_flag() is set.
void check_interrupt();

}  // namespace qc
