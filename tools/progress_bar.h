// Terminal rendering of qc::Progress: "stage  [#####.....]  42%  detail" on stderr, redrawn in place
// at most 10 times a second (a stage's start and its 100% always). Silent when stderr is not a
// terminal or when the display is Off.
#pragma once

#include "core/progress.h"

#include <chrono>
#include <string>

namespace qc::cli {

/// Off: never draws (--quiet); OnTerminal: draws when stderr is a terminal.
enum class ProgressDisplay { Off, OnTerminal };

class ProgressBar : public qc::Progress {
 public:
  explicit ProgressBar(ProgressDisplay display);
  ~ProgressBar() override;
  void stage(const std::string& name, std::int64_t total) override;
  void advance(std::int64_t n) override;
  void detail(const std::string& text) override;
  void finish();

 private:
  enum class Redraw { IfDue, Now };  // IfDue: only if the last drawing is 100 ms old
  void draw(Redraw when);
  bool enabled_;
  std::string name_, detail_;
  std::int64_t total_ = 0, done_ = 0;
  std::chrono::steady_clock::time_point last_draw_{};
  bool drawn_ = false;
};

}  // namespace qc::cli
