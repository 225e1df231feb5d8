#include "audio/hpss.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "audio/mel.h"
#include "audio/stft.h"
#include "core/error.h"

namespace troupe::audio {

namespace {

constexpr size_t kKernel = 31;

// scipy's "reflect" (half-sample symmetric: d c b a | a b c d | d c b a), repeated for
// sequences shorter than the overhang.
size_t reflect_index(int64_t i, int64_t n) {
  const int64_t period = 2 * n;
  int64_t m = i % period;
  if (m < 0) m += period;
  return static_cast<size_t>(m < n ? m : period - 1 - m);
}

// Soft mask (x / max)² / ((x / max)² + (other / max)²); 0.5 where both are below float tiny.
float soft_mask(float x, float other) {
  const float z = std::max(x, other);
  if (z < std::numeric_limits<float>::min()) return 0.5f;
  const float a = (x / z) * (x / z), b = (other / z) * (other / z);
  return a / (a + b);
}

}  // namespace

void median_filter_reflect(const float* in, float* out, size_t n, size_t size) {
  if (size % 2 == 0) throw Error("median filter size must be odd");
  const auto half = static_cast<int64_t>(size / 2), len = static_cast<int64_t>(n);
  auto at = [&](int64_t i) { return in[reflect_index(i, len)]; };
  // A sorted copy of the window. Each step replaces the outgoing value by the incoming one and
  // shifts only the values between their two positions. Positions are found by counting (which
  // vectorises and has no unpredictable branches) rather than by binary search.
  std::vector<float> window;
  for (int64_t i = -half; i <= half; ++i) window.push_back(at(i));
  std::sort(window.begin(), window.end());
  float* w = window.data();
  for (int64_t t = 0; t < len; ++t) {
    out[t] = w[size / 2];
    if (t + 1 == len) break;
    const float outgoing = at(t - half), incoming = at(t + half + 1);
    size_t gone = 0, not_above = 0;  // first index holding `outgoing`; count of values <= incoming
    for (size_t i = 0; i < size; ++i) {
      gone += w[i] < outgoing;
      not_above += w[i] <= incoming;
    }
    // Plain loops: the shifts are a few elements, too short for memmove to pay off.
    if (incoming >= outgoing) {
      size_t i = gone;
      for (; i + 1 < not_above; ++i) w[i] = w[i + 1];
      w[i] = incoming;
    } else {
      size_t i = gone;
      for (; i > not_above; --i) w[i] = w[i - 1];
      w[i] = incoming;
    }
  }
}

namespace {

// The median along time for every bin of a frames × bins matrix. Bins are processed in blocks
// whose time series are gathered into contiguous rows: one cache line per frame and block.
std::vector<float> median_along_time(const std::vector<float>& m, size_t frames, size_t bins) {
  constexpr size_t kBlock = 16;
  std::vector<float> out(m.size()), series(kBlock * frames), filtered(frames);
  for (size_t k0 = 0; k0 < bins; k0 += kBlock) {
    const size_t width = std::min(kBlock, bins - k0);
    for (size_t t = 0; t < frames; ++t) {
      for (size_t b = 0; b < width; ++b) series[b * frames + t] = m[t * bins + k0 + b];
    }
    for (size_t b = 0; b < width; ++b) {
      median_filter_reflect(&series[b * frames], filtered.data(), frames, kKernel);
      for (size_t t = 0; t < frames; ++t) out[t * bins + k0 + b] = filtered[t];
    }
  }
  return out;
}

// |D| median-filtered along time (harmonic) and across bins (percussive). |D| itself is freed
// on return, before the inverse transforms allocate: a lower peak means fewer page faults.
struct MedianMagnitudes {
  std::vector<float> harmonic, percussive;
};

MedianMagnitudes median_magnitudes(const Spectrum& d) {
  std::vector<float> mag(d.data.size()), percussive(d.data.size());
  for (size_t i = 0; i < mag.size(); ++i) mag[i] = complex64_abs(d.data[i]);
  for (size_t t = 0; t < d.frames; ++t) median_filter_reflect(&mag[t * d.bins], &percussive[t * d.bins], d.bins, kKernel);
  return {median_along_time(mag, d.frames, d.bins), std::move(percussive)};
}

}  // namespace

HarmonicPercussive hpss(const std::vector<float>& y) {
  const Spectrum d = stft(y, kMelFftSize, kHop, StftWindow::kHann);
  const size_t frames = d.frames, bins = d.bins;
  const MedianMagnitudes medians = median_magnitudes(d);
  const std::vector<float>& harmonic = medians.harmonic;
  const std::vector<float>& percussive = medians.percussive;

  // Each part is D·mask; it is formed frame by frame inside the inverse transform.
  auto masked = [&](const std::vector<float>& own, const std::vector<float>& other) {
    return [&](size_t t, Complex64* out) {
      for (size_t k = 0; k < bins; ++k) {
        const size_t i = t * bins + k;
        out[k] = d.data[i] * soft_mask(own[i], other[i]);
      }
    };
  };
  return {istft(frames, bins, masked(harmonic, percussive), kHop, y.size()),
          istft(frames, bins, masked(percussive, harmonic), kHop, y.size())};
}

}  // namespace troupe::audio
