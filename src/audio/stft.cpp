#include "audio/stft.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "audio/window.h"

namespace troupe::audio {

size_t centred_frame_count(size_t samples, size_t hop) { return 1 + samples / hop; }

namespace {

// Frame samples y[start, start + n_fft) times the window, zero where the frame overhangs y.
void fill_frame(const std::vector<float>& y, int64_t start, const std::vector<double>& w, double* frame) {
  const auto n_fft = static_cast<int64_t>(w.size()), length = static_cast<int64_t>(y.size());
  const int64_t begin = std::clamp<int64_t>(-start, 0, n_fft), end = std::clamp<int64_t>(length - start, begin, n_fft);
  std::fill(frame, frame + begin, 0.0);
  for (int64_t i = begin; i < end; ++i) frame[i] = w[i] * y[start + i];
  std::fill(frame + end, frame + n_fft, 0.0);
}

// complex128 -> complex64, component by component (std::complex is layout-compatible with T[2]).
void round_to_complex64(const Complex* from, size_t count, Complex64* to) {
  const double* parts = reinterpret_cast<const double*>(from);
  float* rounded = reinterpret_cast<float*>(to);
  for (size_t i = 0; i < 2 * count; ++i) rounded[i] = static_cast<float>(parts[i]);
}

}  // namespace

void for_each_stft_frame(const std::vector<float>& y, size_t n_fft, size_t hop, StftWindow window,
                         const std::function<void(size_t, const Complex64*)>& visit) {
  const std::vector<double> w = window == StftWindow::kHann ? hann_periodic(n_fft) : std::vector<double>(n_fft, 1.0);
  const size_t frames = centred_frame_count(y.size(), hop), bins = n_fft / 2 + 1;
  std::vector<Complex64> rounded(bins);
  RealFft fft(n_fft);
  const auto half = static_cast<int64_t>(n_fft / 2);
  for (size_t t = 0; t < frames; ++t) {
    fill_frame(y, static_cast<int64_t>(t * hop) - half, w, fft.real_buffer());
    fft.forward();
    round_to_complex64(fft.spectrum_buffer(), bins, rounded.data());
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
