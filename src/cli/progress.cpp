#include "cli/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace troupe::cli {

namespace {
constexpr int kBarWidth = 30;

std::string clock_text(double seconds) {
  char text[32];
  const int s = static_cast<int>(seconds);
  std::snprintf(text, sizeof text, "%d:%02d", s / 60, s % 60);
  return text;
}
}  // namespace

ProgressBar::ProgressBar(std::string label, size_t total, bool quiet)
    : label_(std::move(label)), total_(std::max<size_t>(total, 1)), quiet_(quiet), terminal_(::isatty(2) != 0) {}

void ProgressBar::update(size_t done, const std::string& note) {
  if (quiet_) return;
  const double fraction = std::min(1.0, static_cast<double>(done) / static_cast<double>(total_));
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const std::string eta = done > 0 && done < total_ ? " eta " + clock_text(elapsed / fraction - elapsed) : "";
  if (terminal_) {
    const int filled = static_cast<int>(fraction * kBarWidth);
    std::fprintf(stderr, "\r%s [%s%s] %zu/%zu %s%s %s\033[K", label_.c_str(), std::string(filled, '#').c_str(),
                 std::string(kBarWidth - filled, ' ').c_str(), done, total_, clock_text(elapsed).c_str(), eta.c_str(),
                 note.c_str());
    return;
  }
  const auto decile = static_cast<size_t>(fraction * 10);
  if (decile <= last_decile_ && done != total_) return;
  last_decile_ = decile;
  std::fprintf(stderr, "%s: %zu/%zu (%d%%) %s%s %s\n", label_.c_str(), done, total_, static_cast<int>(fraction * 100),
               clock_text(elapsed).c_str(), eta.c_str(), note.c_str());
}

void ProgressBar::finish() {
  if (quiet_ || !terminal_) return;
  std::fprintf(stderr, "\n");
}

}  // namespace troupe::cli
