#include "diffusion/losses.h"

#include "motion/representation.h"
#include "motion/skeleton.h"

namespace troupe::diffusion {
using torch::indexing::None;
using torch::indexing::Slice;

namespace {

torch::Tensor joints_in_metres(const torch::Tensor& frames, const motion::Normalizer& normalizer) {
  const auto metric = normalizer.unnormalize_unclipped(frames);
  auto shape = metric.sizes().vec();
  shape.back() = motion::kSmplJoints;
  shape.push_back(6);
  const auto rot6d = metric.index({"...", Slice(motion::kRot6dBegin, motion::kRot6dEnd)}).reshape(shape);
  const auto root = metric.index({"...", Slice(motion::kRootBegin, motion::kRootEnd)});
  return motion::forward_kinematics_rot6d(motion::smpl_skeleton(), rot6d, root);  // (..., S, 24, 3)
}

torch::Tensor time_difference(const torch::Tensor& x, int64_t time_dim) {
  const int64_t S = x.size(time_dim);
  return x.narrow(time_dim, 1, S - 1) - x.narrow(time_dim, 0, S - 1);
}

}  // namespace

torch::Tensor root_relative_joints(const torch::Tensor& frames, const motion::Normalizer& normalizer) {
  const auto joints = joints_in_metres(frames, normalizer);
  return joints.index({"...", Slice(1, None), Slice()}) - joints.index({"...", Slice(0, 1), Slice()});
}

torch::Tensor contact_foot_velocity(const torch::Tensor& frames, const motion::Normalizer& normalizer) {
  const auto joints = joints_in_metres(frames, normalizer);
  const auto feet = joints.index_select(
      -2, torch::tensor({motion::kFootJoints[0], motion::kFootJoints[1], motion::kFootJoints[2],
                         motion::kFootJoints[3]}, torch::TensorOptions().dtype(torch::kLong).device(frames.device())));
  const int64_t time_dim = feet.dim() - 3;
  auto velocity = torch::cat({time_difference(feet, time_dim), torch::zeros_like(feet.narrow(time_dim, 0, 1))}, time_dim);
  const auto in_contact =
      frames.index({"...", Slice(motion::kContactsBegin, motion::kContactsEnd)}).detach() > 0.95;  // (..., S, 4)
  return velocity * in_contact.unsqueeze(-1).to(velocity.dtype());
}

MotionLosses motion_losses(const torch::Tensor& predicted, const torch::Tensor& target,
                           const motion::Normalizer& normalizer, const tcdiff::TcdiffConfig& config) {
  namespace F = torch::nn::functional;
  const int64_t time_dim = predicted.dim() - 2;
  MotionLosses l;
  l.simple = F::mse_loss(predicted, target);
  const auto body = Slice(motion::kContactsEnd, None);
  l.velocity = F::mse_loss(time_difference(predicted.index({"...", body}), time_dim),
                           time_difference(target.index({"...", body}), time_dim));
  l.rfk = F::mse_loss(root_relative_joints(predicted, normalizer), root_relative_joints(target, normalizer));
  const auto foot_velocity = contact_foot_velocity(predicted, normalizer);
  l.contact = F::mse_loss(foot_velocity, torch::zeros_like(foot_velocity));
  l.total = config.weight_simple * l.simple + config.weight_velocity * l.velocity + config.weight_rfk * l.rfk +
            config.weight_contact * l.contact;
  return l;
}

}  // namespace troupe::diffusion
