#include "motion/skeleton.h"

#include <cmath>

#include "motion/blocks.h"
#include "motion/contacts.h"
#include "motion/rotations.h"
#include "motion/up_axis.h"
#include "test_util.h"

namespace troupe::motion {
namespace {
using testing::expect_close;

TEST(Skeleton, SmplHasTwentyFourJointsWithParentsBeforeChildren) {
  const auto& s = smpl_skeleton();
  ASSERT_EQ(s.num_joints(), 24);
  ASSERT_EQ(s.names.size(), 24u);
  EXPECT_EQ(s.parents[0], -1);
  for (int j = 1; j < 24; ++j) EXPECT_LT(s.parents[j], j);
  EXPECT_EQ(s.names[7], "left_ankle");
  EXPECT_EQ(s.names[11], "right_foot");
  EXPECT_EQ(s.parents[15], 12);  // head hangs off the neck
}

TEST(Skeleton, ZeroPoseGivesTheRestSkeleton) {
  const auto& s = smpl_skeleton();
  const auto root = torch::tensor({0.5, 1.0, -2.0}, torch::kFloat64);
  const auto joints = forward_kinematics_axis_angle(s, torch::zeros({24, 3}, torch::kFloat64), root);
  // Independent truth: rest position = root + sum of offsets along the path to the root.
  const auto offsets = s.offsets.accessor<double, 2>();
  for (int j = 0; j < 24; ++j) {
    double expected[3] = {0.5, 1.0, -2.0};
    for (int k = j; k > 0; k = s.parents[k])
      for (int c = 0; c < 3; ++c) expected[c] += offsets[k][c];
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(joints[j][c].item<double>(), expected[c], 1e-12) << "joint " << j;
  }
}

// Forward kinematics of a song's worth of frames runs a block at a time (motion/blocks.h), with
// the joints of converting every frame at once, batch shape kept.
TEST(Skeleton, LongMotionsGiveTheJointsOfAllFramesAtOnce) {
  torch::manual_seed(3);
  const auto poses = 1.5 * torch::randn({3, kFrameBlock / 2 + 11, 24, 3}, torch::kFloat64);  // 1.5 blocks
  const auto trans = torch::randn({3, kFrameBlock / 2 + 11, 3}, torch::kFloat64);
  const auto& s = smpl_skeleton();
  expect_close(forward_kinematics_axis_angle(s, poses, trans), forward_kinematics(s, axis_angle_to_matrix(poses), trans),
               1e-12, "joints");
}

TEST(Skeleton, TwoJointChainMatchesHandComputation) {
  Skeleton chain;
  chain.names = {"base", "elbow", "tip"};
  chain.parents = {-1, 0, 1};
  chain.offsets = torch::tensor({0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0}, torch::kFloat64).reshape({3, 3});
  // Base and elbow each turn 90 degrees about z: elbow at (0, 1, 0); the tip's bone is turned
  // 180 degrees in total, so it points along -x: tip at (-1, 1, 0).
  auto rotations = torch::zeros({3, 3}, torch::kFloat64);
  rotations[0][2] = M_PI / 2;
  rotations[1][2] = M_PI / 2;
  const auto joints = forward_kinematics_axis_angle(chain, rotations, torch::zeros({3}, torch::kFloat64));
  expect_close(joints, torch::tensor({0.0, 0.0, 0.0, 0.0, 1.0, 0.0, -1.0, 1.0, 0.0}, torch::kFloat64).reshape({3, 3}),
               1e-12);
}

TEST(Skeleton, WorldTransformsChainEveryLocalRotationFromTheRoot) {
  torch::manual_seed(3);
  const auto& s = smpl_skeleton();
  const auto local = axis_angle_to_matrix(torch::randn({4, 24, 3}, torch::kFloat64));
  const auto root = torch::randn({4, 3}, torch::kFloat64);
  const WorldTransforms world = world_transforms(s, local, root);
  expect_close(world.positions, forward_kinematics(s, local, root), 1e-12, "positions");
  // Independent truth: the product of the local rotations along the path from the root.
  for (const int j : {0, 7, 11, 15, 23}) {
    auto expected = torch::eye(3, torch::kFloat64).expand({4, 3, 3});
    for (int k = j; k >= 0; k = s.parents[k]) expected = torch::matmul(local.select(-3, k), expected);
    expect_close(world.rotations.select(-3, j), expected, 1e-12, "joint " + std::to_string(j));
  }
}

TEST(Skeleton, ForwardKinematicsIsBatched) {
  torch::manual_seed(1);
  const auto poses = torch::randn({2, 5, 24, 3}, torch::kFloat64) * 0.5;
  const auto trans = torch::randn({2, 5, 3}, torch::kFloat64);
  const auto batched = forward_kinematics_axis_angle(smpl_skeleton(), poses, trans);
  ASSERT_EQ(batched.sizes(), (std::vector<int64_t>{2, 5, 24, 3}));
  expect_close(batched[1][3], forward_kinematics_axis_angle(smpl_skeleton(), poses[1][3], trans[1][3]), 1e-12);
}

TEST(Skeleton, GradientsFlowThroughForwardKinematicsFrom6d) {
  torch::manual_seed(2);
  const auto root = torch::randn({3}, torch::kFloat64);
  testing::expect_gradient_matches_finite_differences(
      [&](const torch::Tensor& rot6d) { return forward_kinematics_rot6d(smpl_skeleton(), rot6d, root); },
      matrix_to_rot6d(axis_angle_to_matrix(torch::randn({24, 3}, torch::kFloat64) * 0.4)));
}

TEST(UpAxis, YupToZupStandsTheBodyOnTheXyFloor) {
  SmplMotion yup{torch::zeros({1, 24, 3}, torch::kFloat64), torch::tensor({{1.0, 0.9, 2.0}}, torch::kFloat64)};
  const auto zup = yup_to_zup(yup);
  expect_close(zup.trans, torch::tensor({{1.0, -2.0, 0.9}}, torch::kFloat64), 1e-12, "(x, y, z) -> (x, -z, y)");
  const auto joints = forward_kinematics_axis_angle(smpl_skeleton(), zup.poses, zup.trans)[0];
  EXPECT_GT(joints[15][2].item<double>(), joints[0][2].item<double>() + 0.4) << "head above pelvis in z";
  EXPECT_LT(joints[10][2].item<double>(), joints[0][2].item<double>() - 0.7) << "feet below pelvis in z";
}

TEST(UpAxis, RoundTripRestoresTheMotion) {
  torch::manual_seed(3);
  SmplMotion m{torch::randn({4, 24, 3}, torch::kFloat64) * 0.6, torch::randn({4, 3}, torch::kFloat64)};
  const auto back = zup_to_yup(yup_to_zup(m));
  expect_close(back.trans, m.trans, 1e-12);
  expect_close(axis_angle_to_matrix(back.poses), axis_angle_to_matrix(m.poses), 1e-10);
  // Only the global orientation changes.
  expect_close(yup_to_zup(m).poses.narrow(-2, 1, 23), m.poses.narrow(-2, 1, 23), 0.0);
}

TEST(UpAxis, PointConversionsAreExactInverses) {
  const auto zup = torch::tensor({1.0, -2.0, 0.9}, torch::kFloat64).reshape({1, 1, 3});
  const auto yup = zup_to_yup_points(zup);
  EXPECT_DOUBLE_EQ(yup[0][0][0].item<double>(), 1.0);
  EXPECT_DOUBLE_EQ(yup[0][0][1].item<double>(), 0.9);
  EXPECT_DOUBLE_EQ(yup[0][0][2].item<double>(), 2.0);
  EXPECT_TRUE(torch::equal(yup_to_zup_points(yup), zup));
}

TEST(Contacts, StillFeetTouchMovingFeetDoNot) {
  // Frames 0-4 still, then the whole body slides 2 cm per frame.
  const auto rest = forward_kinematics_axis_angle(smpl_skeleton(), torch::zeros({24, 3}, torch::kFloat64),
                                                  torch::zeros({3}, torch::kFloat64));
  std::vector<torch::Tensor> frames;
  for (int t = 0; t < 10; ++t)
    frames.push_back(rest + torch::tensor({t < 5 ? 0.0 : 0.02 * (t - 4), 0.0, 0.0}, torch::kFloat64));
  const auto contacts = foot_contacts(torch::stack(frames));
  ASSERT_EQ(contacts.sizes(), (std::vector<int64_t>{10, 4}));
  for (int t = 0; t < 10; ++t) {
    const double expected = (t < 4 || t == 9) ? 1.0 : 0.0;  // frame 4 moves into frame 5; last frame is still
    for (int f = 0; f < 4; ++f) EXPECT_EQ(contacts[t][f].item<double>(), expected) << "frame " << t;
  }
}

}  // namespace
}  // namespace troupe::motion
