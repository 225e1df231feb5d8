#include "motion/contacts.h"

#include "motion/skeleton.h"

namespace troupe::motion {

torch::Tensor foot_velocities(const torch::Tensor& joints) {
  const auto index = torch::tensor({kFootJoints[0], kFootJoints[1], kFootJoints[2], kFootJoints[3]},
                                   torch::TensorOptions().dtype(torch::kLong).device(joints.device()));
  const auto feet = joints.index_select(-2, index);
  const int64_t time_dim = feet.dim() - 3;
  return torch::cat({torch::diff(feet, 1, time_dim), torch::zeros_like(feet.narrow(time_dim, 0, 1))}, time_dim);
}

torch::Tensor foot_contacts(const torch::Tensor& joints) {
  return (foot_velocities(joints).norm(2, -1) < kContactSpeedThreshold).to(joints.scalar_type());
}

torch::Tensor planted_foot_speeds(const torch::Tensor& joints_zup, const torch::Tensor& contacts, double fps) {
  const auto speed = foot_velocities(joints_zup).narrow(-1, 0, 2).norm(2, -1) * fps;  // (..., T, 4)
  return speed.masked_select(contacts > 0.5);
}

}  // namespace troupe::motion
