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

// Joint positions (..., S, 24, 3) in metres of (..., S, 151) normalized frames: FK after the
// normalizer's affine inverse (unclipped, so out-of-range predictions keep their gradient).
torch::Tensor joints_in_metres(const torch::Tensor& frames, const motion::Normalizer& normalizer);

// present (B, C) bool, false for padding dancers (model/dancer_mask.h): every term is then a
// mean over the real dancers only; undefined or all true gives the unmasked terms exactly.
MotionLosses motion_losses(const torch::Tensor& predicted, const torch::Tensor& target,
                           const motion::Normalizer& normalizer, const tcdiff::TcdiffConfig& config,
                           const torch::Tensor& present = {});

}  // namespace troupe::diffusion
