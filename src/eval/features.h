#pragma once
// The AIST++ motion features that FID, Div, GMR and GMC are built from (metrics.md §2.1, §2.2).
// Every function takes joint positions (..., T, J, 3) in metres, Y-UP, because the features are
// defined Y-up; convert Troupe's Z-up joints with motion::zup_to_yup_points (motion/up_axis.h) first.
#include <torch/torch.h>

#include "motion/up_axis.h"

namespace troupe::eval {

struct KineticOptions {
  double frame_time = 1.0 / 30.0;   // Δt: 1/30 in GCD, 1/60 in AIST++/Bailando (§2.1)
  int64_t window = 2;               // sliding window w; GCD's group features use 1
  bool buggy_acceleration = false;  // reproduce the operator-precedence bug of §2.1
};

// Smoothed velocity v̄(i) for frames i = 1..T-1: (..., T-1, J, 3), §2.1.
torch::Tensor smoothed_velocity(const torch::Tensor& yup, const KineticOptions& options);
// Smoothed acceleration ā(i) for frames i = 1..T-1: (..., T-1, J, 3), §2.1. Frames whose window
// holds no valid term get 0 (the max(count, 1) guard of GCD's fixed utils.py).
torch::Tensor smoothed_acceleration(const torch::Tensor& yup, const KineticOptions& options);

// Per-frame kinetic terms (..., T-1, J, 3): [‖v̄_h‖², v̄_y², ‖ā‖] per joint (§2.1).
torch::Tensor kinetic_terms_per_frame(const torch::Tensor& yup, const KineticOptions& options);
// The 72-d kinetic vector (..., 3J): per-frame terms averaged over the T-1 frames, joint-major.
torch::Tensor kinetic_features(const torch::Tensor& yup, const KineticOptions& options);

// The 32-d geometric ("manual") vector (..., 32) for SMPL joints: the fraction of frames
// t = 1..T-1 at which each predicate of §2.2 holds, with the fixed reference bone lengths.
torch::Tensor geometric_features(const torch::Tensor& yup);

// §2.2 reference lengths (metres), from the fixed-coordinate joints of aistplusplus_api.
constexpr double kHumerusLength = 0.256838;
constexpr double kShoulderWidth = 0.390848;
constexpr double kHipWidth = 0.119247;
// §2.2: the velocity predicates divide by this hard-coded frame time whatever the real fps.
constexpr double kGeometricFrameTime = 1.0 / 120.0;

}  // namespace troupe::eval
