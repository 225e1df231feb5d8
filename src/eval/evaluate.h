#pragma once
// The metric library's entry point: score generated group clips against reference clips under a
// protocol and return a JSON report (metrics, counts, and the protocol with every constant).
// Everything is in memory so that `troupe eval` (or a training loop) can wrap it.
#include <torch/torch.h>

#include <nlohmann/json.hpp>
#include <vector>

#include "eval/protocol.h"
#include "motion/smpl_motion.h"

namespace troupe::eval {

struct GroupClip {
  torch::Tensor joints;                  // (C, T, 24, 3) joint positions, Z-up metres, protocol fps
  std::vector<double> music_beat_times;  // seconds from the clip's first frame; empty: no music
  torch::Tensor requested_trajectory;    // (C, T, 2) pelvis x-y asked for; undefined: none
  motion::SmplMotion smpl;               // poses (C, T, 24, 3), trans (C, T, 3), Z-up; for the mesh TIF
  torch::Tensor contacts;                // (C, T, 4) 0/1 for motion::kFootJoints; undefined: from the motion
};

// How many windows (samples of the group metrics) the protocol scores in a clip of `frames`
// frames: generated clips are capped first (Bailando's 20 s), every clip gives at least one.
int64_t scored_windows(int64_t frames, const Protocol& protocol, bool generated);

// Single-dancer metrics pool every dancer of every (chunked) clip; group metrics take one sample
// per chunk. Beat alignment and formation fidelity skip clips without music or trajectory.
// Throws troupe::Error for malformed clips or fewer than 2 generated or reference samples.
nlohmann::json evaluate(const std::vector<GroupClip>& generated, const std::vector<GroupClip>& reference,
                        const Protocol& protocol);

// The metrics that need no ground truth, for music that has none (a user's song): beat
// alignment, PFC, foot skating, spacing, floor motion, GMC, TIF, freezing. The report has the
// shape of evaluate()'s, without the feature metrics (FID, Div, GMR) and gmc_codancers.
nlohmann::json evaluate_without_reference(const std::vector<GroupClip>& generated, const Protocol& protocol);

}  // namespace troupe::eval
