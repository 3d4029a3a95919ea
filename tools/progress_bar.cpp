#include "tools/progress_bar.h"

#include "tools/cli.h"

#include <cstdio>

namespace qc::cli {

ProgressBar::ProgressBar(ProgressDisplay display)
    : enabled_(display == ProgressDisplay::OnTerminal && stderr_is_tty()) {}
ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::stage(const std::string& name, std::int64_t total) {
  name_ = name;
  total_ = total;
  done_ = 0;
  detail_.clear();
  draw(Redraw::Now);
}
void ProgressBar::advance(std::int64_t n) {
  const bool completes = total_ > 0 && done_ < total_ && done_ + n >= total_;
  done_ += n;
  // A stage's 100% (with its last detail) is always shown, however fast.
  draw(completes ? Redraw::Now : Redraw::IfDue);
}
void ProgressBar::detail(const std::string& text) {
  detail_ = text;
  draw(Redraw::IfDue);
}

void ProgressBar::draw(Redraw when) {
  if (!enabled_) return;
  auto now = std::chrono::steady_clock::now();
  if (when == Redraw::IfDue && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  char line[256];
  if (total_ > 0) {
    int pct = static_cast<int>(100.0 * static_cast<double>(std::min(done_, total_)) / static_cast<double>(total_));
    int filled = pct * 24 / 100;
    std::string bar(static_cast<size_t>(filled), '#');
    bar.append(static_cast<size_t>(24 - filled), '.');
    std::snprintf(line, sizeof line, "\r%-16.16s [%s] %3d%% %-30.30s", name_.c_str(), bar.c_str(), pct, detail_.c_str());
  } else {
    std::snprintf(line, sizeof line, "\r%-16.16s %-56.56s", name_.c_str(), detail_.c_str());
  }
  std::fputs(line, stderr);
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressBar::finish() {
  if (enabled_ && drawn_) {
    std::fputs("\r\033[K", stderr);
    std::fflush(stderr);
    drawn_ = false;
  }
}

}  // namespace qc::cli
