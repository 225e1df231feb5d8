#pragma once
// Extra metrics of metrics.md §9: foot skating, spacing between dancers, formation fidelity and
// freezing. Joints are (..., T, 24, 3) or groups (C, T, 24, 3), Z-UP metres, 30 fps.
#include <torch/torch.h>

namespace troupe::eval {

// LODGE's foot-skating ratio (§9; li-ronghui/LODGE:metric/foot_skating.py), per dancer:
//  1. ground: subtract the frame-0 toe height (mean of both toes if within 0.02 m, else the lower);
//  2. contact: ankle height ≤ 0.08 m and toe height ≤ 0.05 m;
//  3. slide: for the ankle or the toe, |mean(Δx, Δy)| > 0.01 m/frame, Δ = p[t+1] - p[t] (0 on the
//     last frame); LODGE's absolute value of the mean of the two floor components is kept;
//  4. ratio = sliding contact frames / contact frames (0 with no contact frame).
struct FootSkating {
  torch::Tensor left, right;  // (...) ratios
};
FootSkating foot_skating_ratio(const torch::Tensor& joints_zup);

// Pairwise distances of the dancers' pelvis positions on the floor (x-y), one group (C, T, 24, 3).
struct RootSpacing {
  double minimum_distance = 0;      // over all frames and unordered pairs, metres
  double close_frame_fraction = 0;  // frames where some pair is closer than the threshold
};
RootSpacing root_spacing(const torch::Tensor& group_zup, double close_distance);

// How the pelvises travel over the floor (x-y) in one group (C, T, 24, 3) at `fps`: every
// dancer's frame-to-frame speeds, the magnitudes of its accelerations (second differences), and
// whether each dancer-frame lies off the stage |x| <= half_width, |y| <= half_depth.
struct Stage {
  double half_width = 6, half_depth = 4;  // metres, the path planner's stage
};
struct FloorMotion {
  torch::Tensor speeds;         // (C, T - 1) m/s
  torch::Tensor accelerations;  // (C, T - 2) m/s²
  torch::Tensor off_stage;      // (C, T) bool
};
FloorMotion floor_motion(const torch::Tensor& group_zup, double fps, const Stage& stage);

// Formation fidelity: floor distance (metres) of each pelvis from the trajectory that was asked
// for, requested (C, T, 2) x-y positions.
struct FormationFidelity {
  double mean_distance = 0;
  double max_distance = 0;
};
FormationFidelity formation_fidelity(const torch::Tensor& group_zup, const torch::Tensor& requested_xy);

// Freezing rate (our definition; no standard exists): a frame-to-frame step is frozen when it lies
// in a run of at least `min_frames` consecutive frames (min_frames - 1 steps) in which every joint
// moves slower than `speed` (m/s). Returns the fraction of frozen steps of each dancer, (...).
struct FreezingOptions {
  double speed = 0.1;       // m/s, well under the slowest deliberate dance movement
  int64_t min_frames = 15;  // 0.5 s at 30 fps: pauses on a beat are shorter
  double fps = 30.0;
};
torch::Tensor freezing_rate(const torch::Tensor& joints_zup, const FreezingOptions& options);

}  // namespace troupe::eval
