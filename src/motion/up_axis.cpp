#include "motion/up_axis.h"

#include "motion/rotations.h"

namespace troupe::motion {
using torch::indexing::Ellipsis;
using torch::indexing::Slice;

namespace {

// +90 degrees about X (Y-up -> Z-up), written with exact 0/1 entries so points map exactly.
torch::Tensor yup_to_zup_matrix(const torch::TensorOptions& options) {
  return torch::tensor({1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0}, torch::kFloat64).reshape({3, 3}).to(options);
}

SmplMotion rotate(const SmplMotion& m, const torch::Tensor& R) {
  const auto root_orientation = axis_angle_to_matrix(m.poses.index({Ellipsis, 0, Slice()}));
  auto poses = m.poses.clone();
  poses.index_put_({Ellipsis, 0, Slice()}, matrix_to_axis_angle(torch::matmul(R, root_orientation)));
  return {poses, torch::matmul(m.trans, R.to(m.trans.options()).t())};
}

}  // namespace

SmplMotion yup_to_zup(const SmplMotion& yup) { return rotate(yup, yup_to_zup_matrix(yup.poses.options())); }
SmplMotion zup_to_yup(const SmplMotion& zup) { return rotate(zup, yup_to_zup_matrix(zup.poses.options()).t()); }

torch::Tensor yup_to_zup_points(const torch::Tensor& yup) {
  return torch::matmul(yup, yup_to_zup_matrix(yup.options()).t());
}

torch::Tensor zup_to_yup_points(const torch::Tensor& zup) { return torch::matmul(zup, yup_to_zup_matrix(zup.options())); }

}  // namespace troupe::motion
