#include "eval/tif.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "bodies.h"

namespace troupe::eval {
namespace {

constexpr int64_t kFrames = 31;

// Arms down, legs swinging ±0.3 rad about SMPL's lateral axis as in a walk.
torch::Tensor walking_pose() {
  auto poses = testing::arms_down_pose(kFrames);
  const auto swing = 0.3 * torch::sin(2 * M_PI * torch::arange(kFrames, torch::kFloat64) / 15.0);
  poses.select(1, 1).select(1, 0).copy_(swing);
  poses.select(1, 2).select(1, 0).copy_(-swing);
  return poses;
}

double largest_radius() {
  double r = 0;
  for (const auto& c : smpl_bone_capsules()) r = std::max(r, c.radius);
  return r;
}

// Range of the body's joints along `axis` at frame t.
double extent(const torch::Tensor& body, int64_t t, int64_t axis) {
  const auto x = body[t].select(1, axis);
  return (x.max() - x.min()).item<double>();
}

TEST(TifCapsules, CoverEveryBoneOnce) {
  const auto& capsules = smpl_bone_capsules();
  ASSERT_EQ(capsules.size(), 23u);
  std::vector<int> seen(24, 0);
  for (const auto& c : capsules) {
    EXPECT_EQ(motion::smpl_skeleton().parents[c.child], c.parent);
    EXPECT_GT(c.radius, 0.0);
    ++seen[c.child];
  }
  for (int j = 1; j < 24; ++j) EXPECT_EQ(seen[j], 1) << "joint " << j;
}

TEST(Tif, DancersWalkingThroughEachOtherCollideOnlyWhileCrossing) {
  // Both face -y; A walks from y = +1.5 to -1.5, B from -1.5 to +1.5, same pose every frame, so B
  // is A shifted by δ(t) = 3 - 0.2 t along y. A bone and its copy shifted by δ are at most |δ|
  // apart: |δ| < 2 r_max must collide. Bodies whose joint ranges along y are more than 2 r_max
  // apart cannot touch.
  const auto pose = walking_pose();
  auto root_a = torch::zeros({kFrames, 3}, torch::kFloat64), root_b = root_a.clone();
  const auto t = torch::arange(kFrames, torch::kFloat64);
  root_a.select(1, 1) = 1.5 - 0.1 * t;
  root_b.select(1, 1) = -1.5 + 0.1 * t;
  root_a.select(1, 2).fill_(0.95);
  root_b.select(1, 2).fill_(0.95);
  const auto a = testing::body_zup(pose, root_a), b = testing::body_zup(pose, root_b);
  const auto collisions = colliding_pairs_per_frame(torch::stack({a, b}));
  const double r = largest_radius();
  int must = 0;
  for (int64_t f = 0; f < kFrames; ++f) {
    const double delta = std::abs(3.0 - 0.2 * f);
    const int64_t c = collisions[f].item<int64_t>();
    if (delta < 2 * r) {
      EXPECT_EQ(c, 1) << "frame " << f << " should collide (|δ| = " << delta << ")";
      ++must;
    }
    if (delta > extent(a, f, 1) + 2 * r) {
      EXPECT_EQ(c, 0) << "frame " << f << " cannot collide (|δ| = " << delta << ")";
    }
  }
  EXPECT_GE(must, 3);
  const auto colliding = collisions.sum().item<int64_t>();
  EXPECT_LE(colliding, 7) << "collisions must stay near the crossing";
  const auto scores = trajectory_intersection_frequency(torch::stack({a, b}));
  EXPECT_NEAR(scores.unordered_pairs_per_frame, colliding / double(kFrames), 1e-12);
  EXPECT_NEAR(scores.ordered_pairs_per_frame, 2.0 * colliding / kFrames, 1e-12);
  EXPECT_NEAR(scores.pair_slot_fraction, colliding / double(kFrames), 1e-12);  // one pair
  EXPECT_NEAR(scores.frames_with_collision, colliding / double(kFrames), 1e-12);
}

TEST(Tif, DancersOneMetreApartNeverCollide) {
  const auto pose = walking_pose();
  auto root_a = torch::zeros({kFrames, 3}, torch::kFloat64);
  root_a.select(1, 1) = 1.5 - 0.1 * torch::arange(kFrames, torch::kFloat64);
  root_a.select(1, 2).fill_(0.95);
  const auto root_b = root_a + torch::tensor({1.0, 0.0, 0.0}, torch::kFloat64);
  const auto a = testing::body_zup(pose, root_a);
  for (int64_t f = 0; f < kFrames; ++f) ASSERT_LT(extent(a, f, 0) + 2 * largest_radius(), 1.0) << "test premise";
  const auto scores = trajectory_intersection_frequency(torch::stack({a, testing::body_zup(pose, root_b)}));
  EXPECT_EQ(scores.unordered_pairs_per_frame, 0.0);
  EXPECT_EQ(scores.frames_with_collision, 0.0);
}

TEST(Tif, CountsEveryCollidingPairOfAGroup) {
  // Three dancers on one spot collide pairwise: 3 unordered pairs per frame, 6 ordered.
  const auto pose = walking_pose();
  auto root = torch::zeros({kFrames, 3}, torch::kFloat64);
  root.select(1, 2).fill_(0.95);
  const auto body = testing::body_zup(pose, root);
  const auto scores = trajectory_intersection_frequency(torch::stack({body, body, body}));
  EXPECT_EQ(scores.unordered_pairs_per_frame, 3.0);
  EXPECT_EQ(scores.ordered_pairs_per_frame, 6.0);
  EXPECT_EQ(scores.pair_slot_fraction, 1.0);
  EXPECT_EQ(scores.frames_with_collision, 1.0);
}

}  // namespace
}  // namespace troupe::eval
