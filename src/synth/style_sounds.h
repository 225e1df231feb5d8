#pragma once
// The sound of each style: its drum kit and patterns, swing, scale and chord progressions, and the
// timbres and rhythms of its bass, chords and lead.
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "synth/instruments.h"
#include "synth/song_form.h"
#include "synth/styles.h"

namespace troupe::synth::sound {

// Every pattern set keeps a kick or snare on each beat, so that the pulse is never in doubt.
struct DrumPatterns {
  std::string kick, snare, hat, open_hat, perc, perc2;
};

struct DrumKit {
  Hit kick, snare, hat, open_hat, perc, perc2, crash;
};

// Offbeats are pushed late: `ratio` of a pair's length goes to its first note (0.5 is straight),
// pairs of eighths (pairs_per_beat 1) or of sixteenths (2).
struct Swing {
  double ratio = 0.5;
  int pairs_per_beat = 1;

  double beat_fraction(double straight) const {
    const double scaled = straight * pairs_per_beat;
    const double pair = std::floor(scaled), x = scaled - pair;
    const double swung = x < 0.5 ? x * 2.0 * ratio : ratio + (x - 0.5) * 2.0 * (1.0 - ratio);
    return (pair + swung) / pairs_per_beat;
  }
};

using Scale = std::array<int, 7>;
using Progression = std::array<int, 4>;  // scale degrees from 0, one chord per bar

constexpr Scale kMajor = {0, 2, 4, 5, 7, 9, 11};
constexpr Scale kMinor = {0, 2, 3, 5, 7, 8, 10};
constexpr Scale kDorian = {0, 2, 3, 5, 7, 9, 10};

// The progressions of the major-key styles, the default; the minor and Dorian ones are in style_sounds.cpp.
extern const std::vector<Progression> kMajorProgressions;

struct StyleSound {
  Scale scale = kMajor;
  const std::vector<Progression>* progressions = &kMajorProgressions;
  Swing swing;
  DrumKit kit;
  std::array<DrumPatterns, kDensities> drums;
  Tone bass;
  std::string bass_verse, bass_chorus;
  double bass_gate = 0.9;  // fraction of the time to the next note that a note is held
  Tone chords;
  std::string chord_rhythm;
  double chord_gate = 0.9;
  bool sevenths = false;
  Tone lead;
  int arp_steps = 2;     // sixteenths per arpeggio note in the chorus
  int melody_steps = 4;  // sixteenths per melody note in the bridge
  double duck_depth = 0.2;  // how far kicks push the pitched instruments down (side-chain pumping)
};

// The style's defaults; each song varies them a little. Throws troupe::Error for a value outside the enum.
StyleSound style_sound(Style style);

}  // namespace troupe::synth::sound
