#pragma once
// The song renderer: plays each section's bars (drums, bass, chords, arpeggio, melody) in the key and
// progressions it draws for the song, lets the kicks duck the pitched instruments, and mixes the result.
#include <vector>

#include "synth/music.h"
#include "synth/song_form.h"

namespace troupe::synth::sound {

// The samples of a song of `spec` (a checked spec) cut into `sections`, section i playing parts[i];
// normalised to a peak of kSongPeak. Deterministic in the spec.
std::vector<float> render_song(const SongSpec& spec, const std::vector<Section>& sections,
                               const std::vector<Part>& parts);

}  // namespace troupe::synth::sound
