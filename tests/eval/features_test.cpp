#include "eval/features.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "bodies.h"
#include "core/error.h"

namespace troupe::eval {
namespace {

// §2.1 written out literally, one joint, loops over frames: the independent reference.
struct LiteralKinetic {
  double horizontal = 0, vertical = 0, expenditure = 0;
};
LiteralKinetic literal_kinetic(const std::vector<std::array<double, 3>>& p, int w, double dt, bool buggy) {
  const int T = static_cast<int>(p.size());
  LiteralKinetic k;
  for (int i = 1; i < T; ++i) {
    double v[3] = {0, 0, 0}, a[3] = {0, 0, 0};
    int nv = 0, na = 0;
    for (int j = -w; j <= w; ++j) {
      if (i + j - 1 >= 0 && i + j <= T - 1) {
        for (int c = 0; c < 3; ++c) v[c] += p[i + j][c] - p[i + j - 1][c];
        ++nv;
      }
      if (i + j - 1 >= 0 && i + j + 1 <= T - 1) {
        for (int c = 0; c < 3; ++c) {
          const double v2 = (p[i + j + 1][c] - p[i + j][c]) / dt;
          const double v1 = buggy ? p[i + j][c] - p[i + j - 1][c] / dt : (p[i + j][c] - p[i + j - 1][c]) / dt;
          a[c] += (v2 - v1) / dt;
        }
        ++na;
      }
    }
    for (int c = 0; c < 3; ++c) {
      v[c] /= nv * dt;
      a[c] /= std::max(na, 1);
    }
    k.horizontal += v[0] * v[0] + v[2] * v[2];
    k.vertical += v[1] * v[1];
    k.expenditure += std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  }
  k.horizontal /= T - 1;
  k.vertical /= T - 1;
  k.expenditure /= T - 1;
  return k;
}

TEST(KineticFeatures, ConstantVelocityJointMatchesClosedForm) {
  // p[t] = p0 + u t: v̄ = u/Δt everywhere, ā = 0, whatever the window clipping at the ends.
  const double dt = 1.0 / 30.0;
  const int T = 12;
  const auto t = torch::arange(T, torch::kFloat64).reshape({T, 1, 1});
  const auto u = torch::tensor({0.02, -0.01, 0.03, 0.0, 0.05, 0.0}, torch::kFloat64).reshape({1, 2, 3});
  const auto joints = torch::tensor({1.0, 2.0, 3.0, -1.0, 0.0, 0.5}, torch::kFloat64).reshape({1, 2, 3}) + u * t;
  const auto f = kinetic_features(joints, {dt, 2, false});
  ASSERT_EQ(f.sizes(), (std::vector<int64_t>{6}));
  const double expected[6] = {
      (0.02 * 0.02 + 0.03 * 0.03) / (dt * dt), 0.01 * 0.01 / (dt * dt), 0.0, 0.0, 0.05 * 0.05 / (dt * dt), 0.0};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(f[i].item<double>(), expected[i], 1e-9) << "dimension " << i;
}

TEST(KineticFeatures, BuggyAccelerationMeasuresDistanceFromTheOrigin) {
  // A still joint at p0: the fixed extractor gives EE = 0; the bug's v1 = p - p/Δt makes every
  // acceleration term p0 (1 - Δt)/Δt², so EE = ‖p0‖ (1 - Δt)/Δt² (metrics.md §2.1).
  const double dt = 1.0 / 30.0;
  const auto joints = torch::tensor({3.0, 0.0, 4.0}, torch::kFloat64).reshape({1, 1, 3}).repeat({20, 1, 1});
  EXPECT_NEAR(kinetic_features(joints, {dt, 2, false})[2].item<double>(), 0.0, 1e-12);
  EXPECT_NEAR(kinetic_features(joints, {dt, 2, true})[2].item<double>(), 5.0 * (1 - dt) / (dt * dt), 1e-7);
  // Velocity terms are untouched by the bug.
  EXPECT_NEAR(kinetic_features(joints, {dt, 2, true})[0].item<double>(), 0.0, 1e-12);
}

TEST(KineticFeatures, RandomMotionMatchesLiteralDefinition) {
  torch::manual_seed(3);
  const int T = 9;
  const auto joints = torch::randn({T, 2, 3}, torch::kFloat64);
  for (bool buggy : {false, true})
    for (int w : {1, 2}) {
      const auto f = kinetic_features(joints, {1.0 / 60.0, w, buggy});
      for (int j = 0; j < 2; ++j) {
        std::vector<std::array<double, 3>> p(T);
        for (int t = 0; t < T; ++t)
          for (int c = 0; c < 3; ++c) p[t][c] = joints[t][j][c].item<double>();
        const auto k = literal_kinetic(p, w, 1.0 / 60.0, buggy);
        const double scale = std::abs(k.expenditure) + 1.0;
        EXPECT_NEAR(f[3 * j].item<double>(), k.horizontal, 1e-9 * scale) << "w " << w << " buggy " << buggy;
        EXPECT_NEAR(f[3 * j + 1].item<double>(), k.vertical, 1e-9 * scale);
        EXPECT_NEAR(f[3 * j + 2].item<double>(), k.expenditure, 1e-9 * scale);
      }
    }
}

TEST(KineticFeatures, ThreeFramesLeaveOneAccelerationTerm) {
  // T = 3: only k = 1 is valid, and it lies in every frame's window.
  const auto joints = torch::tensor({0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 4.0, 0.0, 0.0}, torch::kFloat64).reshape({3, 1, 3});
  const auto a = smoothed_acceleration(joints, {1.0, 2, false});
  EXPECT_NEAR(a[0][0][0].item<double>(), 2.0, 1e-12);
  EXPECT_NEAR(a[1][0][0].item<double>(), 2.0, 1e-12);
  EXPECT_THROW(kinetic_features(joints.slice(0, 0, 1), {}), Error);
}

// Manual-feature indices (0-based) of §2.2's velocity predicates.
const std::vector<int> kFastFeatures = {12, 13, 21, 22, 31};

TEST(GeometricFeatures, StillBodyHasNoVelocityFeaturesAndGlidingTriggersThem) {
  const int T = 10;
  const auto still_root = torch::tensor({0.0, 0.0, 0.95}, torch::kFloat64).repeat({T, 1});
  auto gliding_root = still_root.clone();
  // 0.01 m/frame is above every `fast` threshold (2.5 hl·τ = 5.4 mm/frame, 2.3 hl·τ = 4.9 mm).
  gliding_root.select(1, 0) = 0.01 * torch::arange(T, torch::kFloat64);
  const auto pose = testing::arms_down_pose(T);
  const auto still = geometric_features(motion::zup_to_yup_points(testing::body_zup(pose, still_root)));
  const auto gliding = geometric_features(motion::zup_to_yup_points(testing::body_zup(pose, gliding_root)));
  ASSERT_EQ(still.sizes(), (std::vector<int64_t>{32}));
  for (int i : kFastFeatures) {
    EXPECT_EQ(still[i].item<double>(), 0.0) << "feature " << i + 1;
    EXPECT_EQ(gliding[i].item<double>(), 1.0) << "feature " << i + 1;
  }
  // `move` features measure motion relative to a body joint, so a rigid glide leaves them at 0.
  for (int i : {4, 5, 9, 10, 11}) EXPECT_EQ(gliding[i].item<double>(), 0.0) << "feature " << i + 1;
  // Standing upright: the knees are straight (angle between thigh and shin bones > 110°), and
  // neither elbow is bent under 110° with the arms hanging.
  for (int i : {6, 7, 19, 20}) EXPECT_EQ(still[i].item<double>(), 0.0) << "feature " << i + 1;
}

TEST(GeometricFeatures, WristSwingingBackwardTriggersTheFirstFeatureOnly) {
  // Feature 1, nmove(neck, rhip, lhip, rwrist, 1.8 hl): the right wrist moves along the normal
  // (lhip - neck) x (rhip - neck), which points backwards (-z in SMPL's frame, where the body faces
  // +z), by more than 1.8 hl·τ = 3.9 mm per frame step (τ = 1/120 s is hard-coded). Move it 1 cm.
  const int T = 6;
  const auto root = torch::tensor({0.0, 0.0, 0.95}, torch::kFloat64).repeat({T, 1});
  auto yup = motion::zup_to_yup_points(testing::body_zup(testing::arms_down_pose(T), root));
  auto backward = yup.clone(), forward = yup.clone();
  const auto drift = 0.01 * torch::arange(T, torch::kFloat64);
  backward.select(1, 21).select(1, 2) -= drift;
  forward.select(1, 21).select(1, 2) += drift;
  EXPECT_EQ(geometric_features(backward)[0].item<double>(), 1.0);
  EXPECT_EQ(geometric_features(forward)[0].item<double>(), 0.0);
  EXPECT_EQ(geometric_features(backward)[1].item<double>(), 0.0) << "feature 2 watches the left wrist";
}

TEST(GeometricFeatures, HeightPredicatesOfAStandingBody) {
  // Features 30/31, nplane(zero, -y, y_min, wrist, -1.2 hl), hold when a wrist is less than
  // 1.2 hl = 0.31 m above the lowest joint; hanging wrists are about 0.7 m up.
  const int T = 4;
  const auto root = torch::tensor({0.0, 0.0, 0.95}, torch::kFloat64).repeat({T, 1});
  const auto f = geometric_features(motion::zup_to_yup_points(testing::body_zup(testing::arms_down_pose(T), root)));
  EXPECT_EQ(f[29].item<double>(), 0.0);
  EXPECT_EQ(f[30].item<double>(), 0.0);
  // Features 17/18: an ankle more than 1.2 hl above the lowest joint; standing, neither is.
  EXPECT_EQ(f[16].item<double>(), 0.0);
  EXPECT_EQ(f[17].item<double>(), 0.0);
}

}  // namespace
}  // namespace troupe::eval
