#include "eval/spacing.h"

#include <gtest/gtest.h>

#include "bodies.h"
#include "core/error.h"

namespace troupe::eval {
namespace {

constexpr int64_t kFrames = 40;

// A standing body on the floor (toes near z = 0) gliding along x by `step` m/frame.
torch::Tensor gliding_body(double step) {
  auto root = torch::zeros({kFrames, 3}, torch::kFloat64);
  root.select(1, 0) = step * torch::arange(kFrames, torch::kFloat64);
  root.select(1, 2).fill_(0.95);
  return testing::body_zup(testing::arms_down_pose(kFrames), root);
}

TEST(FootSkating, StandingStillNeverSlides) {
  const auto r = foot_skating_ratio(gliding_body(0.0));
  EXPECT_EQ(r.left.item<double>(), 0.0);
  EXPECT_EQ(r.right.item<double>(), 0.0);
}

TEST(FootSkating, GlidingFeetSlideOnEveryMovingContactFrame) {
  // 0.03 m/frame along x: |mean(Δx, Δy)| = 0.015 > 0.01 on every frame but the last (Δ = 0 there).
  const auto r = foot_skating_ratio(gliding_body(0.03));
  EXPECT_NEAR(r.left.item<double>(), (kFrames - 1.0) / kFrames, 1e-12);
  EXPECT_NEAR(r.right.item<double>(), (kFrames - 1.0) / kFrames, 1e-12);
}

TEST(FootSkating, KeepsLodgesMeanOfComponentsQuirk) {
  // 0.015 m/frame: the norm exceeds 0.01 but the mean of (Δx, Δy) = 0.0075 does not.
  EXPECT_EQ(foot_skating_ratio(gliding_body(0.015)).left.item<double>(), 0.0);
}

TEST(FootSkating, FeetOffTheGroundAreNoContacts) {
  // Lifted 0.3 m after frame 0 (grounding uses frame 0): only frame 0 is a contact.
  auto body = gliding_body(0.03);
  body.slice(0, 1).select(2, 2) += 0.3;
  EXPECT_EQ(foot_skating_ratio(body).left.item<double>(), 1.0);  // frame 0 slides
}

TEST(RootSpacing, FindsTheClosestPairAndCloseFrames) {
  // Dancer B approaches A along x from 2 m to 0.2 m; C stays 5 m away.
  auto roots = torch::zeros({3, 10, 3}, torch::kFloat64);
  roots[1].select(1, 0) = torch::linspace(2.0, 0.2, 10, torch::kFloat64);
  roots[2].select(1, 1).fill_(5.0);
  const auto group = testing::body_zup(testing::arms_down_pose(10).expand({3, 10, 24, 3}), roots);
  const auto s = root_spacing(group, 0.5);
  EXPECT_NEAR(s.minimum_distance, 0.2, 1e-12);
  EXPECT_NEAR(s.close_frame_fraction, 2.0 / 10.0, 1e-12);  // 0.4 and 0.2 m
  EXPECT_THROW(root_spacing(group.slice(0, 0, 1), 0.5), Error);
}

TEST(FloorMotion, MeasuresSpeedAccelerationAndTheStage) {
  // Dancer A walks along x at 1.5 m/s (0.05 m/frame at 30 fps) from x = 5.5 m, leaving the
  // 6 m half-width stage after 10 frames; B speeds up by 0.3 m/s every frame along y (9 m/s²).
  auto roots = torch::zeros({2, 20, 3}, torch::kFloat64);
  roots[0].select(1, 0) = 5.5 + 0.05 * torch::arange(20, torch::kFloat64);
  const auto t = torch::arange(20, torch::kFloat64);
  roots[1].select(1, 1) = 0.005 * t * (t + 1);  // steps 0.01, 0.02, ...: 0.3 m/s more each frame
  const auto group = testing::body_zup(testing::arms_down_pose(20).expand({2, 20, 24, 3}), roots);
  const FloorMotion m = floor_motion(group, 30.0, Stage{});
  ASSERT_EQ(m.speeds.sizes(), (std::vector<int64_t>{2, 19}));
  EXPECT_NEAR((m.speeds[0] - 1.5).abs().max().item<double>(), 0.0, 1e-9);
  EXPECT_NEAR((m.speeds[1] - 0.3 * (t.slice(0, 1) )).abs().max().item<double>(), 0.0, 1e-9);
  EXPECT_NEAR(m.accelerations[0].abs().max().item<double>(), 0.0, 1e-6);
  EXPECT_NEAR((m.accelerations[1] - 9.0).abs().max().item<double>(), 0.0, 1e-6);
  // x > 6 from frame 11 (x = 6.05) on: 9 of A's 20 frames; B stays on stage.
  EXPECT_EQ(m.off_stage[0].sum().item<int64_t>(), 9);
  EXPECT_EQ(m.off_stage[1].sum().item<int64_t>(), 0);
  EXPECT_THROW(floor_motion(group.slice(1, 0, 2), 30.0, Stage{}), Error);
}

TEST(FormationFidelity, MeasuresFloorDistanceToTheRequest) {
  auto roots = torch::zeros({2, 5, 3}, torch::kFloat64);
  roots.select(2, 2).fill_(0.95);  // height does not count
  const auto group = testing::body_zup(testing::arms_down_pose(5).expand({2, 5, 24, 3}), roots);
  auto requested = torch::zeros({2, 5, 2}, torch::kFloat64);
  requested[1].select(1, 0).fill_(3.0);
  requested[1].select(1, 1).fill_(4.0);
  const auto f = formation_fidelity(group, requested);
  EXPECT_NEAR(f.mean_distance, 2.5, 1e-12);
  EXPECT_NEAR(f.max_distance, 5.0, 1e-12);
  EXPECT_THROW(formation_fidelity(group, requested.slice(1, 0, 4)), Error);
}

TEST(FreezingRate, CountsOnlyLongStillRuns) {
  // Still for frames 0..19 (19 still steps), then dancing; and a 10-frame pause that is too short.
  const auto dancing = testing::dancing_poses(1, kFrames, 0.4, 7)[0];
  auto long_pause = dancing.clone(), short_pause = dancing.clone();
  long_pause.slice(0, 0, 20).copy_(dancing[19].expand({20, 24, 3}));
  short_pause.slice(0, 0, 10).copy_(dancing[9].expand({10, 24, 3}));
  const auto root = torch::tensor({0.0, 0.0, 0.95}, torch::kFloat64).repeat({kFrames, 1});
  const FreezingOptions options;
  const auto rate = [&](const torch::Tensor& poses) {
    return freezing_rate(testing::body_zup(poses, root), options).item<double>();
  };
  EXPECT_NEAR(rate(long_pause), 19.0 / (kFrames - 1), 1e-12);
  EXPECT_EQ(rate(short_pause), 0.0);
  EXPECT_EQ(rate(dancing), 0.0);
}

}  // namespace
}  // namespace troupe::eval
