#include "motion/contacts.h"

#include "motion/skeleton.h"

namespace troupe::motion {
using torch::indexing::Ellipsis;
using torch::indexing::Slice;

torch::Tensor foot_contacts(const torch::Tensor& joints) {
  const auto feet = joints.index_select(-2, torch::tensor({kFootJoints[0], kFootJoints[1], kFootJoints[2],
                                                           kFootJoints[3]}, torch::kLong).to(joints.device()));
  const int64_t time_dim = feet.dim() - 3;
  auto speed = (feet.narrow(time_dim, 1, feet.size(time_dim) - 1) - feet.narrow(time_dim, 0, feet.size(time_dim) - 1))
                   .norm(2, -1);
  auto last = torch::zeros_like(speed.narrow(time_dim, 0, 1));
  speed = torch::cat({speed, last}, time_dim);
  return (speed < kContactSpeedThreshold).to(joints.scalar_type());
}

}  // namespace troupe::motion
