#include "synth/phrase_plan.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "synth/random.h"
#include "synth/small_algebra.h"

namespace troupe::synth::choreography {
namespace {

// The sections' first bars, ascending and without repeats.
std::vector<int> section_first_bars(const ChoreographySpec& spec, int last_bar) {
  std::vector<int> firsts = spec.section_first_bars;
  if (firsts.empty())
    for (int bar = 0; bar <= std::max(last_bar, 0); bar += 8) firsts.push_back(bar);
  std::sort(firsts.begin(), firsts.end());
  firsts.erase(std::unique(firsts.begin(), firsts.end()), firsts.end());
  return firsts;
}

}  // namespace

PhrasePlan::PhrasePlan(const ChoreographySpec& spec, const StyleVocabulary& vocabulary, int last_bar)
    : beats_per_bar_(spec.beats_per_bar) {
  const std::vector<int> firsts = section_first_bars(spec, last_bar);
  for (size_t s = 0; s < firsts.size(); ++s) {
    Rng rng(mix_seed(spec.seed, s));
    Section section;
    section.first_bar = firsts[s];
    section.bars = s + 1 < firsts.size() ? firsts[s + 1] - firsts[s] : 8;
    section.arm_a = static_cast<int>(rng.below(vocabulary.arm_moves.size()));
    section.arm_b = static_cast<int>(rng.below(vocabulary.arm_moves.size()));
    section.alternate = rng.unit() < 0.5;
    section.footwork = static_cast<int>(rng.below(vocabulary.footwork.size()));
    section.turn = section.bars >= 2 && rng.unit() < vocabulary.turn_chance;
    section.turn_direction = rng.unit() < 0.5 ? 1.0 : -1.0;
    sections_.push_back(section);
    if (section.turn) {
      const double first = static_cast<double>((section.first_bar + section.bars - 1) * beats_per_bar_);
      turns_.push_back({first, first + beats_per_bar_, section.turn_direction});
    }
  }
}

const Section& PhrasePlan::section_of_bar(int bar) const {
  size_t s = 0;
  while (s + 1 < sections_.size() && sections_[s + 1].first_bar <= bar) ++s;
  return sections_[s];
}

bool PhrasePlan::is_turn_bar(int bar) const {
  const auto& s = section_of_bar(bar);
  return s.turn && bar == s.first_bar + s.bars - 1;
}

MoveSlot PhrasePlan::arm_move_of_bar(int bar, const StyleVocabulary& vocabulary) const {
  const auto& s = section_of_bar(bar);
  const int slot = floor_div(bar - s.first_bar, 2);
  const bool b_slot = s.alternate ? positive_mod(slot, 2) == 1 : positive_mod(slot, 4) >= 2;
  const int move = b_slot ? s.arm_b : s.arm_a;
  const int move_bars = vocabulary.arm_moves[static_cast<size_t>(move)].bars;
  const int start_bar = move_bars == 2 ? s.first_bar + 2 * slot : bar;
  return {move, static_cast<double>(start_bar * beats_per_bar_)};
}

double turn_angle(const std::vector<TurnBar>& turns, double c) {
  constexpr double a = 0.25;
  const double peak_rate = 1 / (1 - a);
  double angle = 0;
  for (const auto& t : turns) {
    if (c <= t.first_beat) continue;
    const double u = std::min((c - t.first_beat) / (t.last_beat - t.first_beat), 1.0);
    double done;
    if (u < a) done = 0.5 * peak_rate * u * u / a;
    else if (u > 1 - a) done = 1 - 0.5 * peak_rate * (1 - u) * (1 - u) / a;
    else done = peak_rate * (u - a / 2);
    angle += t.direction * 2 * M_PI * done;
  }
  return angle;
}

double turn_weight(const std::vector<TurnBar>& turns, double c) {
  for (const auto& t : turns)
    if (c >= t.first_beat && c < t.last_beat) return ease(std::min(c - t.first_beat, t.last_beat - c) / 0.5);
  return 0;
}

}  // namespace troupe::synth::choreography
