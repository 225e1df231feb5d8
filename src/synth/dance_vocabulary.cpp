#include "synth/dance_vocabulary.h"

#include "synth/small_algebra.h"

namespace troupe::synth::choreography {

ArmPose mix(const ArmPose& a, const ArmPose& b, double u) {
  const auto m = [u](double p, double q) { return p + u * (q - p); };
  return {m(a.elevation, b.elevation), m(a.azimuth, b.azimuth), m(a.twist, b.twist), m(a.elbow, b.elbow)};
}
UpperKey mix(const UpperKey& a, const UpperKey& b, double u) {
  const auto m = [u](double p, double q) { return p + u * (q - p); };
  return {0, mix(a.left, b.left, u), mix(a.right, b.right, u), m(a.twist, b.twist), m(a.lean, b.lean),
          m(a.side, b.side)};
}

UpperKey evaluate_move(const UpperMove& move, double phase, double hit, int beats_per_bar) {
  const double length = move.bars * beats_per_bar;
  const auto& keys = move.keys;
  phase = positive_mod(phase, length);
  size_t k = keys.size() - 1;
  for (size_t i = 0; i < keys.size(); ++i)
    if (keys[i].beat <= phase) k = i;
  const size_t next = (k + 1) % keys.size();
  const double from = keys[k].beat;
  const double span = positive_mod(keys[next].beat - from, length);
  const double s = span > 0 ? positive_mod(phase - from, length) / span : 0;
  return mix(keys[k], keys[next], ease(s / hit));
}

}  // namespace troupe::synth::choreography
