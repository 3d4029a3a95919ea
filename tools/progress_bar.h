// Terminal rendering of qc::Progress: "stage  [#####.....]  42%  detail" on stderr, redrawn in place
// at most 10 times a second. Silent when stderr is not a terminal or when quiet is set.
#pragma once

#include "core/progress.h"

#include <chrono>
#include <string>

namespace qc::cli {

class ProgressBar : public qc::Progress {
 public:
  /// Draws only when enabled (use stderr_is_tty() && !quiet).
  explicit ProgressBar(bool enabled);
  ~ProgressBar() override;
  void stage(const std::string& name, std::int64_t total) override;
  void advance(std::int64_t n) override;
  void detail(const std::string& text) override;
  void finish();

 private:
  void draw(bool force);
  bool enabled_;
  std::string name_, detail_;
  std::int64_t total_ = 0, done_ = 0;
  std::chrono::steady_clock::time_point last_draw_{};
  bool drawn_ = false;
};

}  // namespace qc::cli
