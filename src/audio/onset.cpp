#include "audio/onset.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace troupe::audio {

namespace {

// Frames shifted in front of the flux: the lag (1) plus the STFT centring, n_fft / (2·hop).
constexpr size_t kOnsetDelay = 1 + 2048 / (2 * 512);

double median(std::vector<double>& v) {
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  const double upper = v[mid];
  if (v.size() % 2 == 1) return upper;
  return 0.5 * (upper + *std::max_element(v.begin(), v.begin() + mid));
}

// Python's floor division of a float, as librosa computes its frame counts from seconds.
int64_t seconds_to_frames_floor(double seconds, double sr, size_t hop) {
  return static_cast<int64_t>(std::floor(seconds * sr / static_cast<double>(hop)));
}

struct PeakPickParams {
  int64_t pre_max, post_max, pre_avg, post_avg, wait;
  double delta;
};

// Windows are Python slices x[max(0, n - pre) : n + post], truncated at both ends.
std::vector<size_t> peak_pick(const std::vector<float>& x, const PeakPickParams& p) {
  const auto n_frames = static_cast<int64_t>(x.size());
  std::vector<size_t> peaks;
  double last_onset = -std::numeric_limits<double>::infinity();
  for (int64_t n = 0; n < n_frames; ++n) {
    const int64_t max_begin = std::max<int64_t>(0, n - p.pre_max), max_end = std::min(n_frames, n + p.post_max);
    const float local_max = *std::max_element(x.begin() + max_begin, x.begin() + max_end);
    const int64_t avg_begin = std::max<int64_t>(0, n - p.pre_avg), avg_end = std::min(n_frames, n + p.post_avg);
    double sum = 0.0;
    for (int64_t i = avg_begin; i < avg_end; ++i) sum += x[i];
    // float32 arithmetic as in numpy, where the comparison can be a near tie.
    const float threshold = static_cast<float>(sum / static_cast<double>(avg_end - avg_begin)) + static_cast<float>(p.delta);
    const bool is_peak = x[n] != 0.0f && x[n] == local_max && x[n] >= threshold;
    if (is_peak && static_cast<double>(n) > last_onset + static_cast<double>(p.wait)) {
      peaks.push_back(static_cast<size_t>(n));
      last_onset = static_cast<double>(n);
    }
  }
  return peaks;
}

}  // namespace

std::vector<double> onset_strength(const Matrix& log_mel, BandAggregate aggregate) {
  const size_t frames = log_mel.cols, bands = log_mel.rows;
  std::vector<double> env(frames, 0.0);
  std::vector<double> rise(bands);
  for (size_t t = kOnsetDelay; t < frames; ++t) {
    const size_t current = t - kOnsetDelay + 1;  // flux between frames current-1 and current
    for (size_t m = 0; m < bands; ++m) rise[m] = std::max(0.0, log_mel(m, current) - log_mel(m, current - 1));
    if (aggregate == BandAggregate::kMean) {
      double sum = 0.0;
      for (double v : rise) sum += v;
      env[t] = sum / static_cast<double>(bands);
    } else {
      env[t] = median(rise);
    }
  }
  return env;
}

std::vector<size_t> onset_detect(const std::vector<double>& env, double sr, size_t hop) {
  if (env.empty()) return {};
  const double lo = *std::min_element(env.begin(), env.end());
  std::vector<float> x(env.size());
  for (size_t i = 0; i < env.size(); ++i) x[i] = static_cast<float>(env[i] - lo);
  const float hi = *std::max_element(x.begin(), x.end());
  const float norm = hi + std::numeric_limits<float>::min();
  bool any = false, finite = true;
  for (float& v : x) {
    v /= norm;
    any = any || v != 0.0f;
    finite = finite && std::isfinite(v);
  }
  if (!any || !finite) return {};
  PeakPickParams p;
  p.pre_max = seconds_to_frames_floor(0.03, sr, hop);
  p.post_max = seconds_to_frames_floor(0.0, sr, hop) + 1;
  p.pre_avg = seconds_to_frames_floor(0.10, sr, hop);
  p.post_avg = seconds_to_frames_floor(0.10, sr, hop) + 1;
  p.wait = seconds_to_frames_floor(0.03, sr, hop);
  p.delta = 0.07;
  return peak_pick(x, p);
}

}  // namespace troupe::audio
