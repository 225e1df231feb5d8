#pragma once
// Ellis's dynamic-programming beat tracker exactly as librosa 0.9.2's beat.beat_track, quirks
// included (see audio_features.md §2.8): pre-start candidates scored by the transition weight
// alone, the "first beat" rule, the median rule for the last beat, and a trim whose exclusive
// slice end always drops the last strong beat.
#include <cstddef>
#include <vector>

namespace troupe::audio {

struct BeatTrack {
  double tempo_bpm = 0.0;     // 0 when the envelope is all zero
  std::vector<size_t> beats;  // frame indices, ascending
};

// beat_track(onset_envelope=env, sr, hop_length=hop, start_bpm, tightness=100), the tempo
// estimated by estimate_tempo.
BeatTrack track_beats(const std::vector<double>& env, double sr, size_t hop, double start_bpm);

}  // namespace troupe::audio
