#pragma once
// TIF (Trajectory Intersection Frequency, metrics.md §4.3) with a licence-free body: one capsule
// per SMPL bone (parent joint -> child joint, radius below). No SMPL mesh is needed; it is a
// proxy for the paper's mesh-mesh test, stated as such in every report.
#include <torch/torch.h>

#include <vector>

namespace troupe::eval {

struct BoneCapsule {
  int64_t parent, child;  // SMPL joint indices; the capsule's axis is the bone segment
  double radius;          // metres
};

// The 23 SMPL bones with radii of a slim adult: pelvis-hip 0.10 m, lower spine 0.11 m, chest
// 0.12 m, neck and collars 0.06 m, head 0.10 m, shoulder 0.05 m, upper arm 0.045 m, forearm
// 0.035 m, hand 0.03 m, thigh 0.07 m, shin 0.05 m, foot 0.04 m. They are at or under real body
// half-widths so that dancers who merely touch do not count.
const std::vector<BoneCapsule>& smpl_bone_capsules();

// Per frame, the number of unordered dancer pairs whose bodies intersect (any capsule of one
// dancer overlaps any capsule of the other): group (C, T, 24, 3), any up axis -> (T) int64.
torch::Tensor colliding_pairs_per_frame(const torch::Tensor& group);

// §4.3's normalisations of one group sequence, all reported side by side.
struct TifScores {
  double ordered_pairs_per_frame = 0;    // (a) the paper's literal formula, Σ over i ≠ j
  double unordered_pairs_per_frame = 0;  // (b) the default
  double pair_slot_fraction = 0;         // (c) colliding (frame, unordered pair) slots / all slots
  double frames_with_collision = 0;      // (d) fraction of frames with any collision
};
// From colliding unordered pairs per frame (T) of a group of `dancers`, capsules or mesh.
TifScores tif_scores(const torch::Tensor& colliding_pairs, int64_t dancers);
// tif_scores of the capsule body: group (C, T, 24, 3) joints.
TifScores trajectory_intersection_frequency(const torch::Tensor& group);

}  // namespace troupe::eval
