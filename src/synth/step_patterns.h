#pragma once
// The notation of the styles' one-bar patterns, one character per sixteenth note.
#include <cstddef>
#include <string_view>

#include "synth/music.h"

namespace troupe::synth::sound {

constexpr int kStepsPerBar = 16;  // patterns are written in sixteenth notes
constexpr int kStepsPerBeat = kStepsPerBar / kBeatsPerBar;

// Patterns are one bar of sixteenths: 'X' accent, 'x' normal, 'o' ghost, anything else a rest.
// Bass patterns name chord tones instead: r(oot), t(hird), f(ifth), o(ctave), upper case accented.
inline double hit_velocity(char c) {
  switch (c) {
    case 'X': return 1.0;
    case 'x': return 0.7;
    case 'o': return 0.35;
    default: return 0.0;
  }
}

inline bool is_hit(char c) { return hit_velocity(c) > 0.0; }

// An empty pattern is a silent instrument.
inline double drum_velocity(std::string_view pattern, int step) {
  return static_cast<size_t>(step) < pattern.size() ? hit_velocity(pattern[step]) : 0.0;
}

inline bool is_bass_note(char c) { return std::string_view("rtfoRTFO").find(c) != std::string_view::npos; }

}  // namespace troupe::synth::sound
