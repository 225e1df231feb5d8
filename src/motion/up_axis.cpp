#include "motion/up_axis.h"

#include "motion/rotations.h"

namespace troupe::motion {
using torch::indexing::Ellipsis;
using torch::indexing::Slice;

namespace {

// Rotation about X by `degrees` (+90: Y-up -> Z-up), as a (3, 3) matrix.
torch::Tensor rotation_about_x(double degrees, const torch::TensorOptions& options) {
  const double r = degrees * M_PI / 180.0;
  return torch::tensor({1.0, 0.0, 0.0, 0.0, std::cos(r), -std::sin(r), 0.0, std::sin(r), std::cos(r)}, torch::kFloat64)
      .reshape({3, 3})
      .to(options);
}

SmplMotion rotate_about_x(const SmplMotion& m, double degrees) {
  const auto R = rotation_about_x(degrees, m.poses.options());
  const auto root_orientation = axis_angle_to_matrix(m.poses.index({Ellipsis, 0, Slice()}));
  const auto rotated_root = matrix_to_axis_angle(torch::matmul(R, root_orientation));
  auto poses = m.poses.clone();
  poses.index_put_({Ellipsis, 0, Slice()}, rotated_root);
  const auto trans = torch::matmul(m.trans, R.to(m.trans.options()).t());
  return {poses, trans};
}

}  // namespace

SmplMotion yup_to_zup(const SmplMotion& yup) { return rotate_about_x(yup, 90.0); }
SmplMotion zup_to_yup(const SmplMotion& zup) { return rotate_about_x(zup, -90.0); }

}  // namespace troupe::motion
