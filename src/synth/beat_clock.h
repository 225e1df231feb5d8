#pragma once
// The choreography's clock: beats <-> seconds, linear between the song's beats and extrapolated past the
// ends at the first and last beat intervals.
#include <algorithm>
#include <cstddef>
#include <vector>

namespace troupe::synth::choreography {

class BeatClock {
 public:
  explicit BeatClock(const std::vector<double>& times) : t_(times) {}

  double beat_at(double seconds) const {
    const size_t n = t_.size();
    if (seconds <= t_[0]) return (seconds - t_[0]) / (t_[1] - t_[0]);
    if (seconds >= t_[n - 1]) return static_cast<double>(n - 1) + (seconds - t_[n - 1]) / (t_[n - 1] - t_[n - 2]);
    const size_t i = static_cast<size_t>(std::upper_bound(t_.begin(), t_.end(), seconds) - t_.begin()) - 1;
    return static_cast<double>(i) + (seconds - t_[i]) / (t_[i + 1] - t_[i]);
  }
  double seconds_at(double beat) const {
    const size_t n = t_.size();
    if (beat <= 0) return t_[0] + beat * (t_[1] - t_[0]);
    const double last = static_cast<double>(n - 1);
    if (beat >= last) return t_[n - 1] + (beat - last) * (t_[n - 1] - t_[n - 2]);
    const size_t i = static_cast<size_t>(beat);
    return t_[i] + (beat - static_cast<double>(i)) * (t_[i + 1] - t_[i]);
  }

 private:
  std::vector<double> t_;
};

}  // namespace troupe::synth::choreography
