#pragma once
// Constant-Q transform magnitude as librosa 0.9.2's cqt (vqt with gamma 0) with the defaults
// chroma_cqt/chroma_cens use: fmin C1 shifted by the tuning estimate, 36 bins per octave,
// 7 octaves (252 bins), hop 512. Octaves are computed from the top down, each on a signal
// halved by resampy's kaiser_fast, with 1%-sparsified FFT-domain filters; see
// audio_features.md §2.6(b) for every constant.
#include <vector>

#include "audio/matrix.h"

namespace troupe::audio {

constexpr int kCqtBinsPerOctave = 36;
constexpr int kCqtOctaves = 7;

// 252 × (1 + floor(N/512)) magnitudes. `tuning` is in fractions of a bin (estimate_tuning).
// Supports the rates where librosa needs no early downsampling and picks kaiser_fast (the
// feature sets' 15360 and 30720 Hz); throws troupe::Error for others.
Matrix cqt_magnitude(const std::vector<float>& y, double sr, double tuning);

}  // namespace troupe::audio
