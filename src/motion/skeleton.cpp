#include "motion/skeleton.h"

#include "motion/blocks.h"
#include "motion/rotations.h"

namespace troupe::motion {

namespace {

Skeleton make_smpl() {
  Skeleton s;
  s.names = {"pelvis",     "left_hip",       "right_hip",      "spine1",        "left_knee",  "right_knee",
             "spine2",     "left_ankle",     "right_ankle",    "spine3",        "left_foot",  "right_foot",
             "neck",       "left_collar",    "right_collar",   "head",          "left_shoulder", "right_shoulder",
             "left_elbow", "right_elbow",    "left_wrist",     "right_wrist",   "left_hand",  "right_hand"};
  s.parents = {-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21};
  const std::vector<double> offsets = {
      0.0,         0.0,         0.0,          0.05858135,  -0.08228004, -0.01766408, -0.06030973, -0.09051332,
      -0.01354254, 0.00443945,  0.12440352,   -0.03838522, 0.04345142,  -0.38646945, 0.008037,    -0.04325663,
      -0.38368791, -0.00484304, 0.00448844,   0.1379564,   0.02682033,  -0.01479032, -0.42687458, -0.037428,
      0.01905555,  -0.4200455,  -0.03456167,  -0.00226458, 0.05603239,  0.00285505,  0.04105436,  -0.06028581,
      0.12204243,  -0.03483987, -0.06210566,  0.13032329,  -0.0133902,  0.21163553,  -0.03346758, 0.07170245,
      0.11399969,  -0.01889817, -0.08295366,  0.11247234,  -0.02370739, 0.01011321,  0.08893734,  0.05040987,
      0.12292141,  0.04520509,  -0.019046,    -0.11322832, 0.04685326,  -0.00847207, 0.2553319,   -0.01564902,
      -0.02294649, -0.26012748, -0.01436928,  -0.03126873, 0.26570925,  0.01269811,  -0.00737473, -0.26910836,
      0.00679372,  -0.00602676, 0.08669055,   -0.01063603, -0.01559429, -0.0887537,  -0.00865157, -0.01010708};
  s.offsets = torch::tensor(offsets, torch::kFloat64).reshape({kSmplJoints, 3});
  return s;
}

}  // namespace

const Skeleton& smpl_skeleton() {
  static const Skeleton skeleton = make_smpl();
  return skeleton;
}

namespace {

// Each joint's world position and rotation, in joint order.
struct JointTransforms {
  std::vector<torch::Tensor> positions, rotations;
};

JointTransforms joint_transforms(const Skeleton& skeleton, const torch::Tensor& local_rotations,
                                 const torch::Tensor& root_positions) {
  const int64_t J = skeleton.num_joints();
  TORCH_CHECK(local_rotations.dim() >= 3 && local_rotations.size(-3) == J && local_rotations.size(-1) == 3 &&
                  local_rotations.size(-2) == 3,
              "forward_kinematics: expected local rotations (..., ", J, ", 3, 3), got ", local_rotations.sizes());
  const auto offsets = skeleton.offsets.to(local_rotations.options());
  JointTransforms t{std::vector<torch::Tensor>(J), std::vector<torch::Tensor>(J)};
  t.rotations[0] = local_rotations.select(-3, 0);
  t.positions[0] = root_positions;
  for (int64_t j = 1; j < J; ++j) {
    const int p = skeleton.parents[j];
    const auto& parent_rotation = t.rotations[p];
    t.positions[j] = torch::matmul(parent_rotation, offsets[j].unsqueeze(-1)).squeeze(-1) + t.positions[p];
    t.rotations[j] = torch::matmul(parent_rotation, local_rotations.select(-3, j));
  }
  return t;
}

}  // namespace

WorldTransforms world_transforms(const Skeleton& skeleton, const torch::Tensor& local_rotations,
                                 const torch::Tensor& root_positions) {
  const JointTransforms t = joint_transforms(skeleton, local_rotations, root_positions);
  return {torch::stack(t.positions, -2), torch::stack(t.rotations, -3)};
}

// Positions only: training's FK losses need no stacked rotations.
torch::Tensor forward_kinematics(const Skeleton& skeleton, const torch::Tensor& local_rotations,
                                 const torch::Tensor& root_positions) {
  return torch::stack(joint_transforms(skeleton, local_rotations, root_positions).positions, -2);
}

torch::Tensor forward_kinematics_axis_angle(const Skeleton& skeleton, const torch::Tensor& axis_angle,
                                            const torch::Tensor& root_positions) {
  const auto rotations = axis_angle.reshape({-1, axis_angle.size(-2), 3});
  const auto roots = root_positions.reshape({-1, 3});
  TORCH_CHECK(rotations.size(0) == roots.size(0), "forward_kinematics: ", axis_angle.sizes(), " rotations for ",
              root_positions.sizes(), " roots");
  return in_frame_blocks(rotations.size(0), [&](int64_t begin, int64_t count) {
           return forward_kinematics(skeleton, axis_angle_to_matrix(rotations.narrow(0, begin, count)),
                                     roots.narrow(0, begin, count));
         }).reshape(axis_angle.sizes());
}

torch::Tensor forward_kinematics_rot6d(const Skeleton& skeleton, const torch::Tensor& rot6d,
                                       const torch::Tensor& root_positions) {
  return forward_kinematics(skeleton, rot6d_to_matrix(rot6d), root_positions);
}

}  // namespace troupe::motion
