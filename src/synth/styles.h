#pragma once
// The dance/music styles of Troupe-Synth. A sequence has one style: it picks the song's timbre
// and rhythm (synth/music) and the dancers' movement vocabulary (synth/choreography), so the
// model can learn that music of a kind goes with dance of a kind.
#include <array>
#include <string>

namespace troupe::synth {

enum class Style { kPop, kHipHop, kElectro, kLatin, kFunk };

constexpr std::array<Style, 5> kAllStyles = {Style::kPop, Style::kHipHop, Style::kElectro, Style::kLatin,
                                             Style::kFunk};

// "pop", "hiphop", "electro", "latin", "funk".
std::string style_name(Style style);
// Inverse of style_name; throws troupe::Error listing the valid names.
Style parse_style(const std::string& name);

}  // namespace troupe::synth
