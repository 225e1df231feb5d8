#include "synth/song_form.h"

#include <array>

namespace troupe::synth::sound {

std::string part_label(Part part) {
  switch (part) {
    case Part::kIntro: return "intro";
    case Part::kVerse: return "verse";
    case Part::kChorus: return "chorus";
    case Part::kBridge: return "bridge";
    case Part::kOutro: return "outro";
  }
  return "";
}

Part part_of_section(size_t index, size_t count) {
  constexpr std::array<Part, 6> kCycle = {Part::kVerse, Part::kChorus, Part::kVerse,
                                          Part::kChorus, Part::kBridge, Part::kChorus};
  if (index == 0) return Part::kIntro;
  if (count >= 3 && index == count - 1) return Part::kOutro;
  return kCycle[(index - 1) % kCycle.size()];
}

Arrangement arrangement_of(Part part) {
  Arrangement a;
  switch (part) {
    case Part::kIntro:
    case Part::kOutro:
      a.drums = kSparse;
      a.drum_level = 0.6;
      a.bass = part == Part::kOutro;
      a.held_chords = true;
      a.chord_level = 0.6;
      break;
    case Part::kVerse: break;
    case Part::kChorus:
      a.drums = kFull;
      a.drum_level = 1.0;
      a.arpeggio = a.crash = true;
      a.chord_level = 1.0;
      break;
    case Part::kBridge:
      a.drums = kBridge;
      a.drum_level = 0.9;
      a.melody = a.crash = true;
      a.chord_level = 0.9;
      break;
  }
  return a;
}

}  // namespace troupe::synth::sound
