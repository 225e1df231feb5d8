#pragma once
// Cepstral features from a log-mel matrix (librosa 0.9.2 feature.mfcc with S given, and
// feature.delta with width 3).
#include <cstddef>

#include "audio/matrix.h"

namespace troupe::audio {

constexpr size_t kMfccCount = 20;

// DCT-II with orthonormal scaling along the band axis, first n_mfcc rows kept (no liftering).
Matrix mfcc(const Matrix& log_mel, size_t n_mfcc);

// First derivative along time by a 3-point Savitzky-Golay fit (order 1, scipy mode "interp"):
// (x[t+1] - x[t-1]) / 2 inside; the edge frames reuse the first/last three-frame fit's slope.
Matrix delta_width3(const Matrix& features);

}  // namespace troupe::audio
