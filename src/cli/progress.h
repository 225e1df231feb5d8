#pragma once
// A progress bar on stderr for long stages (dataset preparation, training, sampling). On a
// terminal it redraws one line; in a log (CI, a pipe) it prints a line every 10%, so logs stay
// short. Silent with --quiet.
#include <chrono>
#include <cstddef>
#include <string>

namespace troupe::cli {

class ProgressBar {
 public:
  ProgressBar(std::string label, size_t total, bool quiet);
  // Reports `done` of the total, with an optional note (e.g. the current loss).
  void update(size_t done, const std::string& note = "");
  // Ends the line (on a terminal) with the elapsed time.
  void finish();

 private:
  std::string label_;
  size_t total_;
  bool quiet_, terminal_;
  size_t last_decile_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace troupe::cli
