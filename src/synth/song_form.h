#pragma once
// The form of a song: which part each 8-bar section is (intro, verse, chorus, bridge, outro) and what
// plays in each part, so that the sections differ in density and their boundaries can be heard.
#include <cstddef>
#include <string>

namespace troupe::synth::sound {

enum class Part { kIntro, kVerse, kChorus, kBridge, kOutro };

// "intro", "verse", "chorus", "bridge" or "outro": Section::label.
std::string part_label(Part part);

// Intro, then verse/chorus pairs with a bridge before the third chorus, repeating; songs of three
// or more sections end on an outro.
Part part_of_section(size_t index, size_t count);

// Which of its style's drum pattern sets (StyleSound::drums) a part plays.
enum Density { kSparse, kMain, kFull, kBridge, kDensities };

// What plays in a part: the intro and outro are thin, the chorus is the fullest.
struct Arrangement {
  Density drums = kMain;
  double drum_level = 0.85;
  bool bass = true, arpeggio = false, melody = false, crash = false;
  bool held_chords = false;  // whole-bar pads instead of the style's chord rhythm
  double chord_level = 0.8;
};

Arrangement arrangement_of(Part part);

}  // namespace troupe::synth::sound
