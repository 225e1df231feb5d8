#include "audio/stft.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "audio/window.h"

namespace troupe::audio {

size_t centred_frame_count(size_t samples, size_t hop) { return 1 + samples / hop; }

void for_each_stft_frame(const std::vector<float>& y, size_t n_fft, size_t hop, StftWindow window,
                         const std::function<void(size_t, const Complex64*)>& visit) {
  const std::vector<double> w = window == StftWindow::kHann ? hann_periodic(n_fft) : std::vector<double>(n_fft, 1.0);
  const size_t frames = centred_frame_count(y.size(), hop), bins = n_fft / 2 + 1;
  std::vector<Complex64> rounded(bins);
  RealFft fft(n_fft);
  const auto half = static_cast<int64_t>(n_fft / 2);
  const auto length = static_cast<int64_t>(y.size());
  for (size_t t = 0; t < frames; ++t) {
    const int64_t start = static_cast<int64_t>(t * hop) - half;  // index into y of the frame's first sample
    double* frame = fft.real_buffer();
    for (size_t i = 0; i < n_fft; ++i) {
      const int64_t at = start + static_cast<int64_t>(i);
      frame[i] = (at >= 0 && at < length) ? w[i] * y[at] : 0.0;
    }
    fft.forward();
    const Complex* spectrum = fft.spectrum_buffer();
    for (size_t k = 0; k < bins; ++k) rounded[k] = Complex64(static_cast<float>(spectrum[k].real()), static_cast<float>(spectrum[k].imag()));
    visit(t, rounded.data());
  }
}

Spectrum stft(const std::vector<float>& y, size_t n_fft, size_t hop, StftWindow window) {
  Spectrum s;
  s.frames = centred_frame_count(y.size(), hop);
  s.bins = n_fft / 2 + 1;
  s.data.resize(s.frames * s.bins);
  for_each_stft_frame(y, n_fft, hop, window,
                      [&](size_t t, const Complex64* bins) { std::copy(bins, bins + s.bins, s.data.begin() + t * s.bins); });
  return s;
}

std::vector<float> istft(size_t frames, size_t bins, const std::function<void(size_t, Complex64*)>& frame_at,
                         size_t hop, size_t length) {
  const size_t n_fft = 2 * (bins - 1);
  const std::vector<double> w = hann_periodic(n_fft);
  // librosa only synthesises the frames that can reach the requested length.
  frames = std::min(frames, static_cast<size_t>(std::ceil(double(length + n_fft) / hop)));
  const size_t total = n_fft + hop * (frames - 1);
  std::vector<double> sum(total, 0.0);
  std::vector<Complex64> bins_of_frame(bins);
  RealFft fft(n_fft);
  for (size_t t = 0; t < frames; ++t) {
    frame_at(t, bins_of_frame.data());
    std::copy(bins_of_frame.begin(), bins_of_frame.end(), fft.spectrum_buffer());
    fft.inverse();
    const double* frame = fft.real_buffer();
    for (size_t i = 0; i < n_fft; ++i) sum[t * hop + i] += w[i] * frame[i] / static_cast<double>(n_fft);
  }
  // Sum of squared windows at sample `at`: the frames t with t·hop <= at < t·hop + n_fft.
  auto window_power = [&](size_t at) {
    double p = 0.0;
    const size_t last = std::min(frames - 1, at / hop);
    for (size_t t = at >= n_fft ? (at - n_fft) / hop + 1 : 0; t <= last; ++t) p += w[at - t * hop] * w[at - t * hop];
    return p;
  };
  const double tiny = std::numeric_limits<float>::min();
  std::vector<float> y(length, 0.0f);
  for (size_t i = 0; i < length && i + n_fft / 2 < total; ++i) {
    const size_t at = i + n_fft / 2;
    const double power = window_power(at);
    y[i] = static_cast<float>(power > tiny ? sum[at] / power : sum[at]);
  }
  return y;
}

}  // namespace troupe::audio
