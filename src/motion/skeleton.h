#pragma once
// Kinematic skeletons and batched forward kinematics. The SMPL skeleton is the 24-joint
// hierarchy with the fixed rest offsets of the official TCDiff/EDGE code (betas ignored).
#include <torch/torch.h>

#include <string>
#include <vector>

namespace troupe::motion {

struct Skeleton {
  std::vector<std::string> names;
  std::vector<int> parents;  // -1 for the root; every parent index is smaller than its child's
  torch::Tensor offsets;     // (J, 3) float64 rest-pose bone vectors from the parent, metres

  int64_t num_joints() const { return static_cast<int64_t>(parents.size()); }
};

// SMPL, offsets in SMPL's native Y-up frame (tcdiff_reference.md §5.1).
const Skeleton& smpl_skeleton();

constexpr int64_t kSmplJoints = 24;
// The feet joints whose contacts the 151-d vector carries: L-ankle, R-ankle, L-foot, R-foot.
constexpr int64_t kFootJoints[4] = {7, 8, 10, 11};

// Every joint's world position (..., J, 3) and world rotation (..., J, 3, 3) from local rotation
// matrices (..., J, 3, 3) and root positions (..., 3): world_rot(j) = world_rot(parent) * local_j,
// and joint j sits at world_rot(parent) * offset_j + position(parent).
struct WorldTransforms {
  torch::Tensor positions;
  torch::Tensor rotations;
};
WorldTransforms world_transforms(const Skeleton& skeleton, const torch::Tensor& local_rotations,
                                 const torch::Tensor& root_positions);

// Joint positions (..., J, 3) alone: world_transforms(...).positions.
torch::Tensor forward_kinematics(const Skeleton& skeleton, const torch::Tensor& local_rotations,
                                 const torch::Tensor& root_positions);
// The same from axis-angle (..., J, 3) or 6D (..., J, 6) local rotations.
torch::Tensor forward_kinematics_axis_angle(const Skeleton& skeleton, const torch::Tensor& axis_angle,
                                            const torch::Tensor& root_positions);
torch::Tensor forward_kinematics_rot6d(const Skeleton& skeleton, const torch::Tensor& rot6d,
                                       const torch::Tensor& root_positions);

}  // namespace troupe::motion
