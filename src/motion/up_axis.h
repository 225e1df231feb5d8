#pragma once
// AIOZ-GDance (and SMPL) are Y-up; Troupe's models work Z-up with the floor in x-y, as the
// official code does. The change is a +90° rotation about X: (x, y, z) -> (x, -z, y), applied to
// the root translation and pre-multiplied onto the global orientation. Every conversion in the
// project goes through these two functions.
#include "motion/smpl_motion.h"

namespace troupe::motion {

SmplMotion yup_to_zup(const SmplMotion& yup);
SmplMotion zup_to_yup(const SmplMotion& zup);

// The same change for bare points (..., 3), e.g. FK joint positions: (x, y, z) -> (x, -z, y)
// and back.
torch::Tensor yup_to_zup_points(const torch::Tensor& yup);
torch::Tensor zup_to_yup_points(const torch::Tensor& zup);

}  // namespace troupe::motion
