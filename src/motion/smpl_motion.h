#pragma once
#include <torch/torch.h>

namespace troupe::motion {

// One or more dancers' SMPL motion: local joint rotations and root translation per frame.
struct SmplMotion {
  torch::Tensor poses;  // (..., T, 24, 3) axis-angle; joint 0 is the global orientation
  torch::Tensor trans;  // (..., T, 3) root translation, metres
};

}  // namespace troupe::motion
