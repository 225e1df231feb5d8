#pragma once
#include <torch/torch.h>

namespace troupe::motion {

// A foot joint is in contact while it moves less than this per frame (0.3 m/s at 30 fps),
// the official code's threshold.
constexpr double kContactSpeedThreshold = 0.01;

// Frame-to-frame displacement (..., T, 4, 3) of the joints kFootJoints from joint positions
// (..., T, 24, 3): p[t+1] - p[t], and zero at the last frame.
torch::Tensor foot_velocities(const torch::Tensor& joints);

// Contacts (..., T, 4) as 0/1 for the joints kFootJoints from joint positions (..., T, 24, 3) in
// metres. Speed at frame t is |p[t+1] - p[t]|; the last frame counts as still (official rule).
torch::Tensor foot_contacts(const torch::Tensor& joints);

// Foot skating's samples: the horizontal speeds (m/s) of the joints kFootJoints at every frame
// `contacts` (..., T, 4) marks in contact, from Z-up joint positions (..., T, 24, 3) at `fps`,
// speed at t from p[t+1] - p[t]. 1-D; a planted foot that holds still gives zeros.
torch::Tensor planted_foot_speeds(const torch::Tensor& joints_zup, const torch::Tensor& contacts, double fps);

}  // namespace troupe::motion
