#pragma once
// Human joint limits for SMPL local joint rotations, and a checker that a motion stays inside them.
//
// Every local rotation is split into three angles as R = Ry(y) * Rz(z) * Rx(x), in the joint's parent
// frame at SMPL's rest pose (Y-up body frame: +x is the body's left, +y up, +z forward). The names of the
// angles follow the body part:
//   legs, spine, neck, head   x = flexion (+) / extension (-) for the spine and ankle (+ points the toes
//                             down), extension (+) / flexion (-) for the hips and flexion (+) for the knees;
//                             z = sideways (abduction, side bend); y = axial twist.
//   collars, shoulders        rest is the T-pose: z raises (+) or lowers (-) the arm, y swings it forwards
//                             (- on the left) or backwards, x twists it about its own axis.
//   elbows, wrists            y is the elbow's flexion (- on the left, + on the right), x the forearm twist.
// The table lists left-side joints; a right joint is the mirror image (x kept, y and z negated).
#include <torch/torch.h>

#include <array>
#include <string>

namespace troupe::synth {

struct AngleRange {
  double lo = -180;  // degrees
  double hi = 180;
};

struct JointLimit {
  AngleRange x, y, z;
};

// The limits of the 24 SMPL joints (joint 0, the global orientation, is unbounded), in degrees.
const std::array<JointLimit, 24>& smpl_joint_limits();

// The worst excursion found, or all zero where none.
struct JointLimitViolation {
  int64_t frame = -1;   // index over the flattened leading dimensions
  int joint = -1;
  char axis = ' ';      // 'x', 'y' or 'z'
  double angle = 0;     // degrees
  double excess = 0;    // degrees beyond the range
};

struct JointLimitReport {
  int64_t frames = 0;
  int64_t violations = 0;  // (frame, joint, axis) triples outside their range
  JointLimitViolation worst;

  bool ok() const { return violations == 0; }
  // "ok (N frames)" or "K violations; worst: joint J (name) axis a = A deg at frame F (E deg over)".
  std::string summary() const;
};

// The three angles (..., 24, 3) in degrees, ordered (x, y, z), of axis-angle poses (..., 24, 3).
torch::Tensor joint_angles_yzx(const torch::Tensor& poses);

// Checks axis-angle poses (..., 24, 3) against smpl_joint_limits().
JointLimitReport check_joint_limits(const torch::Tensor& poses);

}  // namespace troupe::synth
