#include "synth/joint_limits.h"

#include <gtest/gtest.h>

#include <cmath>

#include "motion/rotations.h"

namespace troupe::synth {
namespace {

constexpr double kDeg = M_PI / 180.0;

// One frame of poses with a single joint turned by `degrees` about a local axis (0 = x, 1 = y, 2 = z).
torch::Tensor pose_with(int joint, int axis, double degrees) {
  auto poses = torch::zeros({1, 24, 3}, torch::kFloat64);
  poses[0][joint][axis] = degrees * kDeg;
  return poses;
}

TEST(JointLimits, RestPoseIsWithinLimits) {
  const auto report = check_joint_limits(torch::zeros({5, 24, 3}, torch::kFloat64));
  EXPECT_TRUE(report.ok()) << report.summary();
  EXPECT_EQ(report.frames, 5);
}

TEST(JointLimits, AnglesRecoverTheYzxComposition) {
  // R = Ry(y) Rz(z) Rx(x) built from independent elementary rotations.
  const double x = 25, y = -40, z = 15;
  const auto axis = [](int i, double deg) {
    auto v = torch::zeros({3}, torch::kFloat64);
    v[i] = deg * kDeg;
    return motion::axis_angle_to_matrix(v);
  };
  const auto R = torch::matmul(axis(1, y), torch::matmul(axis(2, z), axis(0, x)));
  auto poses = torch::zeros({24, 3}, torch::kFloat64);
  poses[16] = motion::matrix_to_axis_angle(R);
  const auto angles = joint_angles_yzx(poses);
  EXPECT_NEAR(angles[16][0].item<double>(), x, 1e-9);
  EXPECT_NEAR(angles[16][1].item<double>(), y, 1e-9);
  EXPECT_NEAR(angles[16][2].item<double>(), z, 1e-9);
}

TEST(JointLimits, KneeBendsForwardsOnly) {
  EXPECT_TRUE(check_joint_limits(pose_with(4, 0, 120)).ok());
  const auto hyperextended = check_joint_limits(pose_with(4, 0, -20));
  ASSERT_FALSE(hyperextended.ok());
  EXPECT_EQ(hyperextended.worst.joint, 4);
  EXPECT_EQ(hyperextended.worst.axis, 'x');
  EXPECT_NEAR(hyperextended.worst.excess, 15, 1e-9);
  EXPECT_FALSE(check_joint_limits(pose_with(5, 0, 160)).ok());
}

TEST(JointLimits, ElbowsAreMirrorImages) {
  // Left elbow flexion is a negative turn about y, the right elbow's a positive one.
  EXPECT_TRUE(check_joint_limits(pose_with(18, 1, -120)).ok());
  EXPECT_TRUE(check_joint_limits(pose_with(19, 1, 120)).ok());
  EXPECT_FALSE(check_joint_limits(pose_with(18, 1, 30)).ok());
  EXPECT_FALSE(check_joint_limits(pose_with(19, 1, -30)).ok());
  EXPECT_FALSE(check_joint_limits(pose_with(19, 1, 170)).ok());
}

TEST(JointLimits, SpineTwistIsBoundedPerJoint) {
  EXPECT_TRUE(check_joint_limits(pose_with(6, 1, 12)).ok());
  const auto report = check_joint_limits(pose_with(6, 1, 40));
  ASSERT_FALSE(report.ok());
  EXPECT_EQ(report.violations, 1);
  EXPECT_EQ(report.worst.joint, 6);
  EXPECT_NE(report.summary().find("spine2"), std::string::npos) << report.summary();
}

TEST(JointLimits, GlobalOrientationIsFree) {
  EXPECT_TRUE(check_joint_limits(pose_with(0, 2, 170)).ok());
}

}  // namespace
}  // namespace troupe::synth
