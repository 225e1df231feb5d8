#pragma once
// The phrase plan of one dancer's clip: per section (by the seed) two arm moves and their order, a
// footwork move, and whether the section's last bar is a 360-degree turn; and the turns' yaw over time.
// Dancers with the same seed get the same plan, which is what makes them dance in unison.
#include <vector>

#include "synth/choreography.h"
#include "synth/dance_vocabulary.h"

namespace troupe::synth::choreography {

struct Section {
  int first_bar = 0;
  int bars = 8;
  int arm_a = 0, arm_b = 0;
  bool alternate = false;  // A B A B rather than A A B B, in 2-bar slots
  int footwork = 0;
  bool turn = false;
  double turn_direction = 1;
};

struct TurnBar {
  double first_beat, last_beat, direction;
};

// Where an arm move plays: which move and the beat its current run started.
struct MoveSlot {
  int move = 0;
  double start_beat = 0;
  bool operator!=(const MoveSlot& o) const { return move != o.move || start_beat != o.start_beat; }
};

class PhrasePlan {
 public:
  // Sections start at spec.section_first_bars, or every 8 bars up to `last_bar` when there are none.
  PhrasePlan(const ChoreographySpec& spec, const StyleVocabulary& vocabulary, int last_bar);

  // Bars before the first section belong to it.
  const Section& section_of_bar(int bar) const;
  bool is_turn_bar(int bar) const;
  const std::vector<TurnBar>& turns() const { return turns_; }

  // Arm moves run in 2-bar slots; a 1-bar move plays twice in its slot.
  MoveSlot arm_move_of_bar(int bar, const StyleVocabulary& vocabulary) const;

 private:
  int beats_per_bar_;
  std::vector<Section> sections_;
  std::vector<TurnBar> turns_;
};

// The extra yaw of the turns up to beat c: each turn bar adds 360 degrees with a trapezoidal rate
// (accelerate over a quarter of the bar, spin, decelerate), so the yaw is continuous and never jumps, and
// little of the turn is left for the feet that land late in the bar and stay down after it.
double turn_angle(const std::vector<TurnBar>& turns, double c);

// 1 in the middle of a turn bar, easing in and out over half a beat at its ends; 0 elsewhere.
double turn_weight(const std::vector<TurnBar>& turns, double c);

}  // namespace troupe::synth::choreography
