#pragma once
// Tuning estimation as librosa 0.9.2's estimate_tuning(y, sr, bins_per_octave) with piptrack's
// defaults: parabolic peak interpolation on |STFT| (2048/512) between 150 and 4000 Hz, peaks
// above a tenth of their frame's maximum, the louder half of them binned by their deviation from
// the equal-tempered grid. Returns a fraction of a bin, a multiple of 0.01 in [-0.5, 0.5).
#include <cstddef>
#include <vector>

#include "audio/stft.h"

namespace troupe::audio {

constexpr size_t kTuningFftSize = 2048;
constexpr size_t kTuningHop = 512;

// piptrack frame by frame: add() takes each frame of the centred Hann STFT of y
// (kTuningFftSize / kTuningHop), tuning() then estimates from the pitches gathered. For callers
// that already compute that STFT for something else (edge35's mel spectrogram).
class PitchTracker {
 public:
  explicit PitchTracker(double sr);
  void add(const Complex64* frame);
  double tuning(int bins_per_octave) const;

 private:
  struct Pitch {
    float hz;
    float magnitude;
  };
  double sr_;
  size_t first_bin_ = 0, end_bin_ = 0;  // the bins searched for peaks
  std::vector<float> mag_, masked_;     // per-frame scratch
  std::vector<Pitch> pitches_;
};

double estimate_tuning(const std::vector<float>& y, double sr, int bins_per_octave);

}  // namespace troupe::audio
