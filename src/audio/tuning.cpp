#include "audio/tuning.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "audio/stft.h"

namespace troupe::audio {

namespace {

constexpr double kMinHz = 150.0, kMaxHz = 4000.0, kRelativeThreshold = 0.1;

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

PitchTracker::PitchTracker(double sr) : sr_(sr), mag_(kTuningFftSize / 2 + 1), masked_(kTuningFftSize / 2 + 1) {
  // The interior bins whose centre frequency sr·k/n_fft lies in [kMinHz, min(kMaxHz, sr/2)).
  const double max_hz = std::min(kMaxHz, sr / 2.0);
  first_bin_ = mag_.size();
  for (size_t k = 1; k + 1 < mag_.size(); ++k) {
    const double hz = sr * static_cast<double>(k) / static_cast<double>(kTuningFftSize);
    if (hz >= kMinHz && hz < max_hz) {
      first_bin_ = std::min(first_bin_, k);
      end_bin_ = k + 1;
    }
  }
}

// librosa keeps these values in float32, and the histogram can land near a bin edge, so the
// arithmetic is float32 here too.
void PitchTracker::add(const Complex64* frame) {
  const size_t bins = mag_.size();
  // (bin + shift)·sr/n_fft is evaluated in double (numpy promotes the int index), then stored as float32.
  auto hz_of = [this](size_t k, float shift) {
    return static_cast<float>((static_cast<double>(k) + shift) * (sr_ / static_cast<double>(kTuningFftSize)));
  };
  for (size_t k = 0; k < bins; ++k) mag_[k] = complex64_abs(frame[k]);
  const float threshold = static_cast<float>(kRelativeThreshold) * *std::max_element(mag_.begin(), mag_.end());
  for (size_t k = 0; k < bins; ++k) masked_[k] = mag_[k] > threshold ? mag_[k] : 0.0f;
  for (size_t k = first_bin_; k < end_bin_; ++k) {
    const bool local_max = masked_[k] > masked_[k - 1] && masked_[k] >= masked_[k + 1];
    if (!local_max) continue;
    const float avg = 0.5f * (mag_[k + 1] - mag_[k - 1]);
    float denom = 2.0f * mag_[k] - mag_[k + 1] - mag_[k - 1];
    if (std::abs(denom) < std::numeric_limits<float>::min()) denom += 1.0f;
    const float shift = avg / denom;
    pitches_.push_back({hz_of(k, shift), mag_[k] + 0.5f * avg * shift});
  }
}

double PitchTracker::tuning(int bins_per_octave) const {
  std::vector<float> magnitudes;
  for (const Pitch& p : pitches_) {
    if (p.hz > 0.0f) magnitudes.push_back(p.magnitude);
  }
  if (magnitudes.empty()) return 0.0;
  const float threshold = median(magnitudes);
  std::vector<float> selected;
  for (const Pitch& p : pitches_) {
    if (p.hz > 0.0f && p.magnitude >= threshold) selected.push_back(p.hz);
  }
  if (selected.empty()) return 0.0;
  return tuning_from_pitches(selected, bins_per_octave);
}

double estimate_tuning(const std::vector<float>& y, double sr, int bins_per_octave) {
  PitchTracker pitches(sr);
  for_each_stft_frame(y, kTuningFftSize, kTuningHop, StftWindow::kHann,
                      [&](size_t, const Complex64* frame) { pitches.add(frame); });
  return pitches.tuning(bins_per_octave);
}

}  // namespace troupe::audio
