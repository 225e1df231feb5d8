#pragma once
// Test bodies for the metric tests, built with the project's SMPL FK (motion/skeleton.h).
#include <torch/torch.h>

#include <cmath>

#include "motion/skeleton.h"
#include "motion/up_axis.h"

namespace troupe::eval::testing {

// Joints (..., T, 24, 3), Z-up, of SMPL local poses (..., T, 24, 3) (SMPL's own frame: the body
// faces -y once stood up in Z-up) with the pelvis at root_zup (..., T, 3).
inline torch::Tensor body_zup(const torch::Tensor& poses, const torch::Tensor& root_zup) {
  const auto stood_up = motion::yup_to_zup({poses, torch::zeros_like(root_zup)});
  return motion::forward_kinematics_axis_angle(motion::smpl_skeleton(), stood_up.poses, root_zup);
}

// Rest pose with the arms lowered to the sides (shoulders turned 75° about SMPL's forward axis).
inline torch::Tensor arms_down_pose(int64_t frames) {
  auto poses = torch::zeros({frames, 24, 3}, torch::kFloat64);
  poses.select(1, 16).select(1, 2).fill_(-1.3);
  poses.select(1, 17).select(1, 2).fill_(1.3);
  return poses;
}

// Smooth random dancing: every joint angle a sum of three sinusoids of random frequency (0.2-2 Hz
// at 30 fps) and phase, amplitude `amplitude` rad; (dancers, T, 24, 3).
inline torch::Tensor dancing_poses(int64_t dancers, int64_t frames, double amplitude, int seed) {
  torch::manual_seed(seed);
  const auto t = torch::arange(frames, torch::kFloat64).reshape({1, frames, 1, 1, 1}) / 30.0;
  const auto frequency = 0.2 + 1.8 * torch::rand({dancers, 1, 24, 3, 3}, torch::kFloat64);
  const auto phase = 2 * M_PI * torch::rand({dancers, 1, 24, 3, 3}, torch::kFloat64);
  return amplitude / 3.0 * torch::sin(2 * M_PI * frequency * t + phase).sum(-1);
}

// Pelvis paths (dancers, T, 3) Z-up: standing at `spacing` metres apart along x, at pelvis height,
// swaying a little.
inline torch::Tensor standing_roots(int64_t dancers, int64_t frames, double spacing, int seed) {
  torch::manual_seed(seed);
  const auto t = torch::arange(frames, torch::kFloat64).reshape({1, frames}) / 30.0;
  auto roots = torch::zeros({dancers, frames, 3}, torch::kFloat64);
  const auto phase = 2 * M_PI * torch::rand({dancers, 1}, torch::kFloat64);
  roots.select(2, 0) = spacing * torch::arange(dancers, torch::kFloat64).unsqueeze(1) + 0.1 * torch::sin(t + phase);
  roots.select(2, 1) = 0.1 * torch::cos(0.7 * t + phase);
  roots.select(2, 2) = 0.95;
  return roots;
}

}  // namespace troupe::eval::testing
