#include "motion/rotations.h"

#include <cmath>

#include "test_util.h"

namespace troupe::motion {
namespace {
using testing::expect_close;

torch::Tensor random_axis_angles(int64_t n, double max_angle, int seed) {
  torch::manual_seed(seed);
  const auto axis = torch::nn::functional::normalize(torch::randn({n, 3}, torch::kFloat64),
                                                     torch::nn::functional::NormalizeFuncOptions().dim(-1));
  return axis * torch::rand({n, 1}, torch::kFloat64) * max_angle;
}

// Rotations at the awkward angles: none, tiny, near pi and exactly pi, about several axes.
torch::Tensor edge_axis_angles() {
  std::vector<torch::Tensor> rows;
  const auto axes = torch::nn::functional::normalize(
      torch::tensor({1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, -0.3, 0.5, 0.8}, torch::kFloat64)
          .reshape({5, 3}),
      torch::nn::functional::NormalizeFuncOptions().dim(-1));
  for (double angle : {0.0, 1e-9, 1e-5, 0.5, M_PI - 1e-3, M_PI - 1e-6, M_PI}) rows.push_back(axes * angle);
  return torch::cat(rows, 0);
}

// Two axis-angle vectors of angle pi describe the same rotation with either sign.
torch::Tensor same_rotation(const torch::Tensor& a, const torch::Tensor& b) {
  return (axis_angle_to_matrix(a) - axis_angle_to_matrix(b)).abs().amax({-1, -2});
}

TEST(Rotations, MatrixOfQuarterTurnAboutZMapsXToY) {
  const auto R = axis_angle_to_matrix(torch::tensor({0.0, 0.0, M_PI / 2}, torch::kFloat64));
  expect_close(torch::matmul(R, torch::tensor({1.0, 0.0, 0.0}, torch::kFloat64)),
               torch::tensor({0.0, 1.0, 0.0}, torch::kFloat64), 1e-12);
}

TEST(Rotations, MatricesAreProperRotations) {
  const auto R = axis_angle_to_matrix(torch::cat({random_axis_angles(200, M_PI, 1), edge_axis_angles()}));
  expect_close(torch::matmul(R, R.transpose(-1, -2)), torch::eye(3, torch::kFloat64).expand_as(R), 1e-12);
  expect_close(torch::linalg::det(R), torch::ones({R.size(0)}, torch::kFloat64), 1e-12);
}

TEST(Rotations, AxisAngleMatrix6dRoundTrip) {
  const auto aa = random_axis_angles(500, M_PI - 1e-3, 2);
  const auto R = axis_angle_to_matrix(aa);
  const auto R_back = rot6d_to_matrix(matrix_to_rot6d(R));
  expect_close(R_back, R, 1e-12, "6D round trip");
  expect_close(matrix_to_axis_angle(R_back), aa, 1e-9, "axis-angle back");
}

TEST(Rotations, EdgeAnglesRoundTrip) {
  const auto aa = edge_axis_angles();
  const auto back = matrix_to_axis_angle(rot6d_to_matrix(matrix_to_rot6d(axis_angle_to_matrix(aa))));
  EXPECT_LE(same_rotation(back, aa).max().item<double>(), 1e-5);
  expect_close(back.norm(2, -1), aa.norm(2, -1), 1e-5, "angles");
  // Below pi the axis-angle vector itself comes back, not only the rotation.
  const auto below_pi = aa.norm(2, -1) < M_PI - 1e-7;
  expect_close(back.index({below_pi}), aa.index({below_pi}), 1e-5, "vectors below pi");
}

TEST(Rotations, Float32RoundTripWithin1e5) {
  const auto aa = torch::cat({random_axis_angles(300, M_PI - 1e-3, 3), edge_axis_angles()}).to(torch::kFloat32);
  const auto back = matrix_to_axis_angle(rot6d_to_matrix(matrix_to_rot6d(axis_angle_to_matrix(aa))));
  EXPECT_LE(same_rotation(back.to(torch::kFloat64), aa.to(torch::kFloat64)).max().item<double>(), 1e-5);
}

TEST(Rotations, QuaternionAxisAngleRoundTrip) {
  const auto aa = torch::cat({random_axis_angles(300, M_PI - 1e-4, 4), edge_axis_angles()});
  const auto q = axis_angle_to_quaternion(aa);
  expect_close(q.norm(2, -1), torch::ones({aa.size(0)}, torch::kFloat64), 1e-12, "unit quaternions");
  EXPECT_LE(same_rotation(quaternion_to_axis_angle(q), aa).max().item<double>(), 1e-9);
  // matrix -> quaternion picks w >= 0 and agrees with the direct conversion up to sign.
  const auto q_from_matrix = matrix_to_quaternion(axis_angle_to_matrix(aa));
  EXPECT_TRUE((q_from_matrix.select(-1, 0) >= 0).all().item<bool>());
  expect_close((q_from_matrix * q).sum(-1).abs(), torch::ones({aa.size(0)}, torch::kFloat64), 1e-9, "same rotation");
}

TEST(Rotations, QuaternionProductComposesRotations) {
  const auto a = random_axis_angles(50, M_PI, 5), b = random_axis_angles(50, M_PI, 6);
  const auto composed = quaternion_to_matrix(quaternion_multiply(axis_angle_to_quaternion(a), axis_angle_to_quaternion(b)));
  expect_close(composed, torch::matmul(axis_angle_to_matrix(a), axis_angle_to_matrix(b)), 1e-12);
}

TEST(Rotations, ConjugateIsTheInverseRotation) {
  const auto q = axis_angle_to_quaternion(random_axis_angles(16, M_PI, 4));
  expect_close(quaternion_to_matrix(quaternion_conjugate(q)), quaternion_to_matrix(q).transpose(-1, -2), 1e-12);
}

TEST(Rotations, Rot6dOfAnyInputIsOrthonormal) {
  torch::manual_seed(8);
  const auto R = rot6d_to_matrix(torch::randn({100, 6}, torch::kFloat64));
  expect_close(torch::matmul(R, R.transpose(-1, -2)), torch::eye(3, torch::kFloat64).expand_as(R), 1e-12);
  expect_close(torch::linalg::det(R), torch::ones({100}, torch::kFloat64), 1e-12);
}

TEST(Rotations, Rot6dIsTheFirstTwoRows) {
  const auto R = axis_angle_to_matrix(torch::tensor({0.3, -0.2, 0.9}, torch::kFloat64));
  expect_close(matrix_to_rot6d(R), R.index({torch::indexing::Slice(0, 2)}).reshape({6}), 0.0);
}

TEST(Rotations, SlerpEndpointsMidpointAndShortPath) {
  const auto from = axis_angle_to_quaternion(torch::tensor({0.0, 0.0, 0.0}, torch::kFloat64));
  const auto to = axis_angle_to_quaternion(torch::tensor({0.0, 0.0, M_PI / 2}, torch::kFloat64));
  const auto t = [](double v) { return torch::tensor(v, torch::kFloat64); };
  expect_close(quaternion_slerp(from, to, t(0.0)), from, 1e-12);
  expect_close(quaternion_slerp(from, to, t(1.0)), to, 1e-12);
  expect_close(quaternion_to_axis_angle(quaternion_slerp(from, to, t(0.5))),
               torch::tensor({0.0, 0.0, M_PI / 4}, torch::kFloat64), 1e-12);
  // -to is the same rotation; slerp must still take the 45-degree path, not the 315-degree one.
  expect_close(quaternion_to_axis_angle(quaternion_slerp(from, -to, t(0.5))),
               torch::tensor({0.0, 0.0, M_PI / 4}, torch::kFloat64), 1e-12);
  // Nearly identical quaternions (the linear branch) stay unit length.
  const auto near = axis_angle_to_quaternion(torch::tensor({0.0, 0.0, 1e-6}, torch::kFloat64));
  EXPECT_NEAR(quaternion_slerp(from, near, t(0.3)).norm().item<double>(), 1.0, 1e-12);
}

TEST(Rotations, GradientsOfRot6dToMatrixAreExact) {
  torch::manual_seed(9);
  testing::expect_gradient_matches_finite_differences(rot6d_to_matrix, torch::randn({4, 6}, torch::kFloat64));
}

TEST(Rotations, GradientOfAxisAngleToMatrixIsFiniteAtZero) {
  testing::expect_gradient_matches_finite_differences(axis_angle_to_matrix, torch::zeros({2, 3}, torch::kFloat64));
  testing::expect_gradient_matches_finite_differences(axis_angle_to_matrix, random_axis_angles(3, 3.0, 10));
}

}  // namespace
}  // namespace troupe::motion
