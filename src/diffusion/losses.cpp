#include "diffusion/losses.h"

#include "model/dancer_mask.h"
#include "motion/contacts.h"
#include "motion/representation.h"
#include "motion/skeleton.h"

namespace troupe::diffusion {
using torch::indexing::None;
using torch::indexing::Slice;

torch::Tensor joints_in_metres(const torch::Tensor& frames, const motion::Normalizer& normalizer) {
  const auto metric = normalizer.unnormalize_unclipped(frames);
  auto shape = metric.sizes().vec();
  shape.back() = motion::kSmplJoints;
  shape.push_back(6);
  const auto rot6d = metric.index({"...", Slice(motion::kRot6dBegin, motion::kRot6dEnd)}).reshape(shape);
  const auto root = metric.index({"...", Slice(motion::kRootBegin, motion::kRootEnd)});
  return motion::forward_kinematics_rot6d(motion::smpl_skeleton(), rot6d, root);
}

namespace {

// (FK(d) - FK(p)) of Eq. 9: every joint relative to its own root.
torch::Tensor root_relative(const torch::Tensor& joints) {
  return joints.index({"...", Slice(1, None), Slice()}) - joints.index({"...", Slice(0, 1), Slice()});
}

}  // namespace

MotionLosses motion_losses(const torch::Tensor& predicted, const torch::Tensor& target,
                           const motion::Normalizer& normalizer, const tcdiff::TcdiffConfig& config,
                           const torch::Tensor& present) {
  using model::present_mse;
  const int64_t time_dim = predicted.dim() - 2;
  const auto predicted_joints = joints_in_metres(predicted, normalizer);  // FK once per side
  const auto target_joints = joints_in_metres(target, normalizer);
  MotionLosses l;
  l.simple = present_mse(predicted, target, present);
  const auto body = Slice(motion::kContactsEnd, None);
  l.velocity = present_mse(torch::diff(predicted.index({"...", body}), 1, time_dim),
                           torch::diff(target.index({"...", body}), 1, time_dim), present);
  l.rfk = present_mse(root_relative(predicted_joints), root_relative(target_joints), present);
  // EDGE's foot loss: foot speed where the model itself predicts contact (normalized > 0.95).
  const auto in_contact =
      predicted.index({"...", Slice(motion::kContactsBegin, motion::kContactsEnd)}).detach() > 0.95;  // (..., S, 4)
  const auto foot_velocity = motion::foot_velocities(predicted_joints) * in_contact.unsqueeze(-1).to(predicted.dtype());
  l.contact = present_mse(foot_velocity, torch::zeros_like(foot_velocity), present);
  l.total = config.weight_simple * l.simple + config.weight_velocity * l.velocity + config.weight_rfk * l.rfk +
            config.weight_contact * l.contact;
  return l;
}

}  // namespace troupe::diffusion
