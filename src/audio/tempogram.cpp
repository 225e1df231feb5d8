#include "audio/tempogram.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "audio/fft.h"
#include "audio/window.h"

namespace troupe::audio {

namespace {

// np.pad(mode="linear_ramp", end_values=0): ramps from 0 up to the edge value, excluding it.
std::vector<double> pad_with_ramps(const std::vector<double>& x, size_t width) {
  std::vector<double> padded(x.size() + 2 * width, 0.0);
  const double first = x.front(), last = x.back();
  const double first_step = first / static_cast<double>(width), last_step = last / static_cast<double>(width);
  for (size_t i = 0; i < width; ++i) {
    padded[i] = static_cast<double>(i) * first_step;
    padded[padded.size() - 1 - i] = static_cast<double>(i) * last_step;
  }
  std::copy(x.begin(), x.end(), padded.begin() + width);
  return padded;
}

size_t next_power_of_two(size_t n) {
  size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

// Calls visit(t, lags) for every frame t with its win_length autocorrelation lags, divided by
// their maximum; `lags` is valid during the call only, so callers that reduce over frames need
// not hold the whole tempogram.
template <typename Visit>
void for_each_tempogram_column(const std::vector<double>& env, size_t win_length, Visit visit) {
  if (env.empty()) return;
  const std::vector<double> padded = pad_with_ramps(env, win_length / 2);
  const std::vector<double> window = hann_periodic(win_length);
  std::vector<double> lags(win_length);
  // Zero-padding to >= 2·win - 1 makes the circular autocorrelation a linear one.
  RealFft fft(next_power_of_two(2 * win_length - 1));
  // The inverse FFT is unnormalised; n is a power of two, so multiplying by 1/n is exact, the
  // same as numpy's division by n.
  const double inverse_n = 1.0 / static_cast<double>(fft.size());
  for (size_t t = 0; t < env.size(); ++t) {
    double* buffer = fft.real_buffer();
    for (size_t i = 0; i < win_length; ++i) buffer[i] = padded[t + i] * window[i];
    std::fill(buffer + win_length, buffer + fft.size(), 0.0);  // the inverse overwrote the padding
    fft.forward();
    Complex* spectrum = fft.spectrum_buffer();
    for (size_t k = 0; k < fft.size() / 2 + 1; ++k) spectrum[k] = std::norm(spectrum[k]);
    fft.inverse();
    double peak = 0.0;
    for (size_t lag = 0; lag < win_length; ++lag) peak = std::max(peak, std::abs(buffer[lag] * inverse_n));
    const double scale = peak < std::numeric_limits<double>::min() ? 1.0 : peak;
    for (size_t lag = 0; lag < win_length; ++lag) lags[lag] = buffer[lag] * inverse_n / scale;
    visit(t, lags.data());
  }
}

}  // namespace

Matrix tempogram(const std::vector<double>& env, size_t win_length) {
  Matrix tg(win_length, env.size());
  for_each_tempogram_column(env, win_length, [&](size_t t, const double* lags) {
    for (size_t lag = 0; lag < win_length; ++lag) tg(lag, t) = lags[lag];
  });
  return tg;
}

double estimate_tempo(const std::vector<double>& env, double sr, size_t hop, double start_bpm) {
  constexpr double kWindowSeconds = 8.0, kMaxTempo = 320.0;
  // time_to_frames: int(8·sr) samples, floor-divided by hop.
  const size_t win = static_cast<size_t>(static_cast<int64_t>(kWindowSeconds * sr) / static_cast<int64_t>(hop));
  // The tempogram's mean over frames, summed frame by frame in order.
  std::vector<double> lag_sums(win, 0.0);
  for_each_tempogram_column(env, win, [&](size_t, const double* lags) {
    for (size_t lag = 0; lag < win; ++lag) lag_sums[lag] += lags[lag];
  });
  double best_score = -std::numeric_limits<double>::infinity();
  double best_bpm = 0.0;
  bool allowed = false;  // lags up to the first tempo below kMaxTempo are excluded
  for (size_t lag = 1; lag < win; ++lag) {
    const double bpm = 60.0 * sr / (static_cast<double>(hop) * static_cast<double>(lag));
    allowed = allowed || bpm < kMaxTempo;
    if (!allowed) continue;
    const double mean = lag_sums[lag] / static_cast<double>(env.size());
    const double octaves = std::log2(bpm) - std::log2(start_bpm);
    const double score = std::log1p(1e6 * mean) - 0.5 * octaves * octaves;
    if (score > best_score) {
      best_score = score;
      best_bpm = bpm;
    }
  }
  return best_bpm;
}

}  // namespace troupe::audio
