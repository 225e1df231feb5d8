#pragma once
// Autocorrelation tempogram and global tempo estimate (librosa 0.9.2 feature.tempogram and
// beat.tempo with their defaults).
#include <cstddef>
#include <vector>

#include "audio/matrix.h"

namespace troupe::audio {

// win_length × frames. Column t autocorrelates the Hann-windowed envelope frames t - win/2 ...
// t + win/2 - 1 (linear ramps to zero pad the ends), lags 0 ... win-1, then divides by its
// maximum (all-zero columns stay zero).
Matrix tempogram(const std::vector<double>& env, size_t win_length);

// beat.tempo(onset_envelope=env, sr, hop_length=hop, start_bpm): the 8-s tempogram averaged over
// frames, weighted by a log-normal prior (one octave wide) around start_bpm, tempi at or above
// 320 BPM excluded. Always 60·sr/(hop·lag) for an integer lag.
double estimate_tempo(const std::vector<double>& env, double sr, size_t hop, double start_bpm);

}  // namespace troupe::audio
