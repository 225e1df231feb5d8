#pragma once
// The 151-d per-dancer frame vector the models see (tcdiff_reference.md §1.5):
//
//   [0, 4)    foot contacts of joints 7, 8, 10, 11 (0/1)
//   [4, 6)    root x, y on the floor (Z-up): the trajectory
//   [6, 7)    root height z
//   [7, 151)  24 joints x 6D local rotation (first two rows of each rotation matrix)
#include <torch/torch.h>

#include "motion/smpl_motion.h"

namespace troupe::motion {

constexpr int64_t kFrameDim = 151;
constexpr int64_t kContactsBegin = 0, kContactsEnd = 4;
constexpr int64_t kTrajectoryBegin = 4, kTrajectoryEnd = 6;  // root x, y
constexpr int64_t kRootBegin = 4, kRootEnd = 7;              // root x, y, z
constexpr int64_t kRot6dBegin = 7, kRot6dEnd = 151;

// Z-up motion (poses (..., T, 24, 3), trans (..., T, 3)) -> (..., T, 151). Contacts come from
// the FK joint positions of the motion itself.
torch::Tensor encode_motion(const SmplMotion& zup);

struct DecodedMotion {
  SmplMotion motion;       // Z-up
  torch::Tensor contacts;  // (..., T, 4) as stored in the vector (0/1 for encoded data)
};
// (..., T, 151) -> motion; 6D blocks are orthonormalized first, so any model output decodes.
DecodedMotion decode_motion(const torch::Tensor& frames);

}  // namespace troupe::motion
