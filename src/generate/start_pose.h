#pragma once
// `troupe generate --start-pose FILE`: a pose every dancer begins the dance with. It is held as
// the known part of the first window's first frame at every DDIM step (inpainting), so the
// model's motion starts from it and continues it; the floor path is the trajectory's as always.
#include <torch/torch.h>

#include <string>

#include "motion/normalizer.h"
#include "motion/representation.h"

namespace troupe::generate {

// The 151-d channels a start pose holds: root height and the 24 joint rotations.
constexpr int64_t kStartPoseBegin = motion::kRootEnd - 1, kStartPoseEnd = motion::kRot6dEnd;

struct StartPose {
  torch::Tensor poses;  // (24, 3) float64 axis-angle, Z-up; joint 0 is the root orientation
  double height = 0;    // root height, metres
};

// Frame `frame` of dancer `dancer` in a motion file: a Troupe motion.npz (`troupe generate`'s
// output) or an AIOZ-GDance motion pickle (.pkl). Throws Error naming the file for a file of
// another kind, a dancer or frame it does not have, or what its reader refuses.
StartPose read_start_pose(const std::string& path, int64_t dancer = 0, int64_t frame = 0);

// The first window's known part for `dancers` dancers: values (1, dancers, window, 151) with
// frame 0 the pose, normalized by `normalizer`, and the mask (1, 1, window, 151) of its root
// height and joint rotations.
struct StartPoseKnown {
  torch::Tensor values, mask;
};
StartPoseKnown start_pose_known(const StartPose& pose, const motion::Normalizer& normalizer, int64_t dancers,
                                int64_t window);

}  // namespace troupe::generate
