#include "motion/representation.h"

#include "motion/blocks.h"
#include "motion/contacts.h"
#include "motion/rotations.h"
#include "motion/skeleton.h"

namespace troupe::motion {
using torch::indexing::Ellipsis;
using torch::indexing::Slice;

torch::Tensor encode_motion(const SmplMotion& zup) {
  TORCH_CHECK(zup.poses.dim() >= 3 && zup.poses.size(-2) == kSmplJoints && zup.poses.size(-1) == 3,
              "encode_motion: poses must be (..., T, 24, 3), got ", zup.poses.sizes());
  const auto rotations = axis_angle_to_matrix(zup.poses);
  const auto joints = forward_kinematics(smpl_skeleton(), rotations, zup.trans);
  const auto contacts = foot_contacts(joints);
  const auto rot6d = matrix_to_rot6d(rotations).flatten(-2);  // (..., T, 144)
  return torch::cat({contacts, zup.trans, rot6d}, -1);
}

DecodedMotion decode_motion(const torch::Tensor& frames) {
  TORCH_CHECK(frames.size(-1) == kFrameDim, "decode_motion: last dimension must be 151, got ", frames.sizes());
  const auto rot6d = frames.index({Ellipsis, Slice(kRot6dBegin, kRot6dEnd)}).reshape({-1, kSmplJoints, 6});
  auto shape = frames.sizes().vec();
  shape.back() = kSmplJoints;
  shape.push_back(3);
  DecodedMotion out;
  out.motion.poses = in_frame_blocks(rot6d.size(0), [&](int64_t begin, int64_t count) {
                       return matrix_to_axis_angle(rot6d_to_matrix(rot6d.narrow(0, begin, count)));
                     }).reshape(shape);
  out.motion.trans = frames.index({Ellipsis, Slice(kRootBegin, kRootEnd)});
  out.contacts = frames.index({Ellipsis, Slice(kContactsBegin, kContactsEnd)});
  return out;
}

}  // namespace troupe::motion
