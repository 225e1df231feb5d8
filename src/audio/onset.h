#pragma once
// Onset strength and onset (peak) detection as librosa 0.9.2's onset_strength and
// onset_detect with their defaults.
#include <cstddef>
#include <vector>

#include "audio/matrix.h"

namespace troupe::audio {

enum class BandAggregate {
  kMean,    // librosa's default (EDGE)
  kMedian,  // Bailando's percussive envelope
};

// Spectral flux of a log-mel matrix: per frame, the positive increase of each band over the
// previous frame, aggregated over bands; shifted right by lag + n_fft/(2·hop) = 3 frames (so
// frames 0-2 are zero) and cut to the input's frame count.
std::vector<double> onset_strength(const Matrix& log_mel, BandAggregate aggregate);

// onset_detect(onset_envelope=env, sr, hop_length=hop): normalises env to [0, 1], then
// peak_pick with the defaults (pre/post max 0.03 s / +1 frame, pre/post average 0.1 s /
// +1 frame, wait 0.03 s, all floor-divided into frames; delta 0.07). Returns frame indices.
std::vector<size_t> onset_detect(const std::vector<double>& env, double sr, size_t hop);

}  // namespace troupe::audio
