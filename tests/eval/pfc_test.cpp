#include "eval/pfc.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "bodies.h"

namespace troupe::eval {
namespace {

constexpr int64_t kFrames = 60;
const int64_t kFeet[4] = {7, 10, 8, 11};

// Pelvis height bobbing 5 cm with a 20-frame period: the root accelerates up and down.
double bob(int64_t t) { return 0.95 + 0.05 * std::sin(2 * M_PI * t / 20.0); }

// A standing body whose pelvis follows bob(t) and glides along x by `glide` m/frame.
torch::Tensor bobbing_body(double glide) {
  auto root = torch::zeros({kFrames, 3}, torch::kFloat64);
  for (int64_t t = 0; t < kFrames; ++t) {
    root[t][0] = glide * t;
    root[t][2] = bob(t);
  }
  return testing::body_zup(testing::arms_down_pose(kFrames), root);
}

// The feet stay where they were at frame 0 (knees taking up the bob).
torch::Tensor with_planted_feet(torch::Tensor joints) {
  for (int64_t f : kFeet) joints.select(1, f).copy_(joints[0][f].expand({kFrames, 3}));
  return joints;
}

TEST(Pfc, StillBodyScoresZero) {
  const auto root = torch::tensor({0.0, 0.0, 0.95}, torch::kFloat64).repeat({kFrames, 1});
  const auto joints = testing::body_zup(testing::arms_down_pose(kFrames), root);
  EXPECT_EQ(physical_foot_contact(joints).item<double>(), 0.0);  // EDGE would divide 0 by 0 here
}

TEST(Pfc, PlantedFeetScoreZeroWhateverThePelvisDoes) {
  EXPECT_EQ(physical_foot_contact(with_planted_feet(bobbing_body(0.0))).item<double>(), 0.0);
}

TEST(Pfc, SlidingFeetScoreTheClosedForm) {
  // Every foot slides `glide` m/frame horizontally, so PFC = 10⁴ glide² mean_t â[t] with
  // â[t] = max(a_z, 0)/max over t, a_z[t] = bob(t+1) - 2 bob(t) + bob(t-1) (over DT², which cancels),
  // t = 1..S-2; the horizontal pelvis acceleration is 0.
  const double glide = 0.02;
  std::vector<double> upward;
  for (int64_t t = 1; t < kFrames - 1; ++t) upward.push_back(std::max(bob(t + 1) - 2 * bob(t) + bob(t - 1), 0.0));
  const double peak = *std::max_element(upward.begin(), upward.end());
  double mean = 0;
  for (double a : upward) mean += a / peak / upward.size();
  const double expected = 1e4 * glide * glide * mean;
  const double sliding = physical_foot_contact(bobbing_body(glide)).item<double>();
  EXPECT_NEAR(sliding, expected, 1e-9 * expected);
  EXPECT_GT(sliding, physical_foot_contact(with_planted_feet(bobbing_body(0.0))).item<double>());
}

// §3.4 written out with loops over frames: the independent reference for the index offsets.
double literal_edge_pfc(const torch::Tensor& joints) {
  const int64_t S = joints.size(0);
  const auto p = [&](int64_t t, int64_t j, int64_t c) { return joints[t][j][c].item<double>(); };
  std::vector<double> root_acceleration;
  for (int64_t t = 1; t < S - 1; ++t) {
    double a[3];
    for (int c = 0; c < 3; ++c) a[c] = (p(t + 1, 0, c) - 2 * p(t, 0, c) + p(t - 1, 0, c)) * 30.0 * 30.0;
    a[2] = std::max(a[2], 0.0);
    root_acceleration.push_back(std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]));
  }
  const double peak = *std::max_element(root_acceleration.begin(), root_acceleration.end());
  const auto speed = [&](int64_t t, int64_t j) {  // backward difference at frame t + 1
    return std::hypot(p(t + 1, j, 0) - p(t, j, 0), p(t + 1, j, 1) - p(t, j, 1));
  };
  double total = 0;
  for (int64_t t = 1; t < S - 1; ++t)
    total +=
        std::min(speed(t, 7), speed(t, 10)) * std::min(speed(t, 8), speed(t, 11)) * root_acceleration[t - 1] / peak;
  return 1e4 * total / (S - 2);
}

TEST(Pfc, RandomMotionMatchesEdgesIndexing) {
  torch::manual_seed(8);
  const auto joints = torch::randn({25, 24, 3}, torch::kFloat64) * 0.05;
  EXPECT_NEAR(physical_foot_contact(joints).item<double>(), literal_edge_pfc(joints), 1e-9);
}

TEST(Pfc, IsBatchedOverDancers) {
  const auto batch = torch::stack({bobbing_body(0.02), with_planted_feet(bobbing_body(0.0))});
  const auto pfc = physical_foot_contact(batch);
  ASSERT_EQ(pfc.sizes(), (std::vector<int64_t>{2}));
  EXPECT_NEAR(pfc[0].item<double>(), physical_foot_contact(bobbing_body(0.02)).item<double>(), 1e-12);
  EXPECT_EQ(pfc[1].item<double>(), 0.0);
}

}  // namespace
}  // namespace troupe::eval
