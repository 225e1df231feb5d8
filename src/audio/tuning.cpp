#include "audio/tuning.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "audio/stft.h"

namespace troupe::audio {

namespace {

constexpr size_t kFftSize = 2048;
constexpr size_t kHop = 512;
constexpr double kMinHz = 150.0, kMaxHz = 4000.0, kRelativeThreshold = 0.1;

struct Pitch {
  float hz;
  float magnitude;
};

// piptrack. librosa keeps these values in float32, and the histogram below can land near a bin
// edge, so the arithmetic is float32 here too.
std::vector<Pitch> track_pitches(const std::vector<float>& y, double sr) {
  const size_t bins = kFftSize / 2 + 1;
  const double max_hz = std::min(kMaxHz, sr / 2.0);
  std::vector<float> mag(bins), masked(bins);
  std::vector<Pitch> pitches;
  // (bin + shift)·sr/n_fft is evaluated in double (numpy promotes the int index), then stored as float32.
  auto hz_of = [sr](size_t k, float shift) {
    return static_cast<float>((static_cast<double>(k) + shift) * (sr / static_cast<double>(kFftSize)));
  };
  for_each_stft_frame(y, kFftSize, kHop, StftWindow::kHann, [&](size_t, const Complex64* frame) {
    for (size_t k = 0; k < bins; ++k) mag[k] = std::abs(frame[k]);
    const float threshold = static_cast<float>(kRelativeThreshold) * *std::max_element(mag.begin(), mag.end());
    for (size_t k = 0; k < bins; ++k) masked[k] = mag[k] > threshold ? mag[k] : 0.0f;
    for (size_t k = 1; k + 1 < bins; ++k) {
      const double hz = sr * static_cast<double>(k) / static_cast<double>(kFftSize);
      if (hz < kMinHz || hz >= max_hz) continue;
      const bool local_max = masked[k] > masked[k - 1] && masked[k] >= masked[k + 1];
      if (!local_max) continue;
      const float avg = 0.5f * (mag[k + 1] - mag[k - 1]);
      float denom = 2.0f * mag[k] - mag[k + 1] - mag[k - 1];
      if (std::abs(denom) < std::numeric_limits<float>::min()) denom += 1.0f;
      const float shift = avg / denom;
      pitches.push_back({hz_of(k, shift), mag[k] + 0.5f * avg * shift});
    }
  });
  return pitches;
}

float median(std::vector<float> v) {
  std::sort(v.begin(), v.end());
  const size_t mid = v.size() / 2;
  return v.size() % 2 ? v[mid] : 0.5f * (v[mid - 1] + v[mid]);
}

// pitch_tuning: deviation from the A440 grid in bins, folded into [-0.5, 0.5), histogrammed on
// 100 bins of width 0.01; the left edge of the first fullest bin.
double tuning_from_pitches(const std::vector<float>& hz, int bins_per_octave) {
  constexpr int kBins = 100;
  std::vector<double> edges(kBins + 1);
  for (int i = 0; i <= kBins; ++i) edges[i] = -0.5 + static_cast<double>(i) * (1.0 / kBins);
  edges[kBins] = 0.5;
  std::vector<int> counts(kBins, 0);
  for (float f : hz) {
    float residual = std::fmod(static_cast<float>(bins_per_octave) * std::log2(f / 27.5f), 1.0f);
    if (residual < 0.0f) residual += 1.0f;  // np.mod takes the sign of the divisor
    if (residual >= 0.5f) residual -= 1.0f;
    const double r = residual;
    if (r < edges.front() || r > edges.back()) continue;
    const auto upper = std::upper_bound(edges.begin(), edges.end(), r);
    const int bin = std::min<int>(kBins - 1, static_cast<int>(upper - edges.begin()) - 1);
    ++counts[bin];
  }
  const auto fullest = std::max_element(counts.begin(), counts.end());
  return edges[fullest - counts.begin()];
}

}  // namespace

double estimate_tuning(const std::vector<float>& y, double sr, int bins_per_octave) {
  const std::vector<Pitch> pitches = track_pitches(y, sr);
  std::vector<float> magnitudes;
  for (const Pitch& p : pitches) {
    if (p.hz > 0.0f) magnitudes.push_back(p.magnitude);
  }
  if (magnitudes.empty()) return 0.0;
  const float threshold = median(magnitudes);
  std::vector<float> selected;
  for (const Pitch& p : pitches) {
    if (p.hz > 0.0f && p.magnitude >= threshold) selected.push_back(p.hz);
  }
  if (selected.empty()) return 0.0;
  return tuning_from_pitches(selected, bins_per_octave);
}

}  // namespace troupe::audio
