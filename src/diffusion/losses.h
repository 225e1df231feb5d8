#pragma once
// The TCDiff training objective (paper §3.3): L = w_simple L_simple + w_vel L_vel
// + w_RFK L_RFK + w_contact L_contact, on (B, C, S, 151) normalized motion.
#include <torch/torch.h>

#include "model/tcdiff/config.h"
#include "motion/normalizer.h"

namespace troupe::diffusion {

struct MotionLosses {
  torch::Tensor simple;    // MSE of x0 over every channel (Eq. 2)
  torch::Tensor velocity;  // MSE of the frame-to-frame change of every non-contact channel
  torch::Tensor rfk;       // Relative Forward-Kinematic loss (Eq. 9)
  torch::Tensor contact;   // foot speed where the model predicts contact
  torch::Tensor total;
};

// Joints relative to their own root, (FK(d) - FK(p)) of Eq. 9, for (..., S, 151) normalized
// frames; FK runs in metres (the normalizer's affine inverse), so the loss has a real scale.
torch::Tensor root_relative_joints(const torch::Tensor& frames, const motion::Normalizer& normalizer);

// Foot-joint speed (..., S, 4, 3) of the predicted motion, zero where its own contact channel
// (normalized) is below 0.95 and at the last frame (EDGE's foot loss).
torch::Tensor contact_foot_velocity(const torch::Tensor& frames, const motion::Normalizer& normalizer);

MotionLosses motion_losses(const torch::Tensor& predicted, const torch::Tensor& target,
                           const motion::Normalizer& normalizer, const tcdiff::TcdiffConfig& config);

}  // namespace troupe::diffusion
