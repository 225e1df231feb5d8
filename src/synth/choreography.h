#pragma once
// The dancers' motion of Troupe-Synth: one dancer's full-body SMPL motion along a floor path given by the
// path planner, danced to the song's beats in the movement vocabulary of a style.
//
// What a dancer does: steps that touch down on beats (half beats in fast footwork and turns) with the
// stance foot planted flat and still in the world, a knee bounce on the beat, hip sway, torso twist and
// lean, head nods, 1-2-bar arm moves chosen per 8-bar section, and now and then a 360-degree step turn.
// Legs are solved with analytic two-bone IK so the planted ankles land exactly on their footprints. See
// docs/synth.md (Choreography) for what the motion contains and what it does not.
#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "motion/smpl_motion.h"
#include "synth/styles.h"

namespace troupe::synth {

struct ChoreographySpec {
  Style style = Style::kPop;
  std::vector<double> beat_times;       // seconds, ascending, at least two (ground truth from the song)
  int beats_per_bar = 4;                // beat 0 is a downbeat
  std::vector<int> section_first_bars;  // bar where each section starts; empty: a section every 8 bars
  double fps = 30;
  int64_t frames = 0;
  uint64_t seed = 0;                    // the phrases and their order: same seed => same phrases (unison)
  double phrase_offset_beats = 0;       // canon: this dancer runs the phrases delayed by this many beats
};

// While a foot is planted its toe joint (10/11) sits this high above the floor z = 0 (the joint centre,
// not the sole), the foot is flat and its ankle (7/8) about 6 cm higher.
constexpr double kPlantedToeHeight = 0.02;

// path: (frames, 2) float64 root x, y on the floor in metres, Z-up world; facing: (frames) yaw in radians
// about +z (0 = facing -y, the audience). Returns Z-up SMPL motion: poses (frames, 24, 3) axis-angle and
// trans (frames, 3) metres, both float64. Deterministic in the spec. Throws troupe::Error on bad input.
motion::SmplMotion choreograph_dancer(const ChoreographySpec& spec, const torch::Tensor& path,
                                      const torch::Tensor& facing);

}  // namespace troupe::synth
