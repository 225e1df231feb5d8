#pragma once
// Tuning estimation as librosa 0.9.2's estimate_tuning(y, sr, bins_per_octave) with piptrack's
// defaults: parabolic peak interpolation on |STFT| (2048/512) between 150 and 4000 Hz, peaks
// above a tenth of their frame's maximum, the louder half of them binned by their deviation from
// the equal-tempered grid. Returns a fraction of a bin, a multiple of 0.01 in [-0.5, 0.5).
#include <vector>

namespace troupe::audio {

double estimate_tuning(const std::vector<float>& y, double sr, int bins_per_octave);

}  // namespace troupe::audio
