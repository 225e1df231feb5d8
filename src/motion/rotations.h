#pragma once
// Rotation conversions, batched over any leading dimensions and differentiable.
//
// Conventions (shared by the whole project):
//   axis-angle  (..., 3)     rotation vector, angle = its norm in radians
//   quaternion  (..., 4)     (w, x, y, z), Hamilton product; functions that return one pick w >= 0
//   matrix      (..., 3, 3)  acts on column vectors: v' = R v
//   6D          (..., 6)     the first two ROWS of R, row-major [R00 R01 R02 R10 R11 R12]
//                            (the official TCDiff/EDGE convention)
#include <torch/torch.h>

namespace troupe::motion {

torch::Tensor axis_angle_to_quaternion(const torch::Tensor& axis_angle);
torch::Tensor quaternion_to_axis_angle(const torch::Tensor& quaternion);
torch::Tensor quaternion_to_matrix(const torch::Tensor& quaternion);
torch::Tensor matrix_to_quaternion(const torch::Tensor& matrix);
torch::Tensor axis_angle_to_matrix(const torch::Tensor& axis_angle);
torch::Tensor matrix_to_axis_angle(const torch::Tensor& matrix);
torch::Tensor matrix_to_rot6d(const torch::Tensor& matrix);
// Gram-Schmidt on the two rows; any non-degenerate 6D input gives a proper rotation.
torch::Tensor rot6d_to_matrix(const torch::Tensor& rot6d);

torch::Tensor quaternion_multiply(const torch::Tensor& a, const torch::Tensor& b);
// (w, -x, -y, -z): the inverse of a unit quaternion.
torch::Tensor quaternion_conjugate(const torch::Tensor& quaternion);
// Shortest-path spherical interpolation; t broadcasts against the quaternions' leading dims.
torch::Tensor quaternion_slerp(const torch::Tensor& from, const torch::Tensor& to, const torch::Tensor& t);

}  // namespace troupe::motion
