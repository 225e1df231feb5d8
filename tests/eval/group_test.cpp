#include "eval/group.h"

#include <gtest/gtest.h>

#include <cmath>

#include "bodies.h"
#include "eval/frechet.h"

namespace troupe::eval {
namespace {

constexpr int64_t kFrames = 90;
constexpr double kDt = 1.0 / 30.0;

// Two dancers side by side; `same_dance` gives both the first dancer's poses and sway.
torch::Tensor duet(bool same_dance, int seed, double amplitude = 0.4) {
  auto poses = testing::dancing_poses(2, kFrames, amplitude, seed);
  auto roots = testing::standing_roots(2, kFrames, 1.2, seed);
  if (same_dance) {
    poses[1] = poses[0];
    roots[1] = roots[0] + torch::tensor({1.2, 0.0, 0.0}, torch::kFloat64);
  }
  return motion::zup_to_yup_points(testing::body_zup(poses, roots));
}

TEST(Dtw, PathFollowsDtaidistanceTieRules) {
  // a = [0, 1, 2], b = [0, 2]: the accumulated costs are D = [[0, 4], [1, 1], [5, 1]]. Walking back
  // from (2, 1), the diagonal (1, 0) and "up" (1, 1) tie at 1; the diagonal wins.
  const auto a = torch::tensor({0.0, 1.0, 2.0}, torch::kFloat64).unsqueeze(1);
  const auto b = torch::tensor({0.0, 2.0}, torch::kFloat64).unsqueeze(1);
  const std::vector<std::pair<int64_t, int64_t>> expected = {{0, 0}, {1, 0}, {2, 1}};
  EXPECT_EQ(dtw_path(a, b), expected);
}

TEST(Dtw, IdenticalSequencesAlignOnTheDiagonal) {
  torch::manual_seed(6);
  const auto x = torch::randn({7, 4}, torch::kFloat64);
  const auto path = dtw_path(x, x);
  ASSERT_EQ(path.size(), 7u);
  for (int64_t t = 0; t < 7; ++t) EXPECT_EQ(path[t], std::make_pair(t, t));
}

// A dancer who dances in 1-second bursts, every other second (`in_phase`) or in the seconds between.
torch::Tensor bursts(int seed, bool in_phase) {
  const int64_t T = 120;
  const auto t = torch::arange(T, torch::kFloat64).reshape({T, 1, 1}) / 30.0;
  const auto envelope = torch::sin(M_PI * t + (in_phase ? 0.0 : M_PI)).clamp_min(0.0).square();
  return testing::dancing_poses(1, T, 0.6, seed)[0] * envelope;
}

double gmc_of(const torch::Tensor& poses_a, const torch::Tensor& poses_b, int seed) {
  auto roots = testing::standing_roots(2, poses_a.size(0), 1.2, seed);
  roots[1] = roots[0] + torch::tensor({1.2, 0.0, 0.0}, torch::kFloat64);
  return group_motion_correlation(motion::zup_to_yup_points(testing::body_zup(torch::stack({poses_a, poses_b}), roots)), kDt);
}

TEST(Gmc, IdenticalDancersCorrelateMoreThanUnrelatedOnes) {
  // GCD's GMC is an unnormalised dot product of log-kinetic features, so it separates dancers by
  // when they spend energy: a copy of the same bursts scores far above an unrelated dance whose
  // bursts fall between them (about 10x here).
  for (int seed : {1, 2, 3}) {
    const auto a = bursts(seed, true);
    const double identical = gmc_of(a, a, seed);
    const double unrelated = gmc_of(a, bursts(seed + 50, false), seed);
    EXPECT_GT(identical, 3.0 * unrelated) << "seed " << seed;
    EXPECT_GT(unrelated, 0.0);
  }
}

TEST(Gmc, IdenticalDancersScoreTheMeanSquaredFeatureNorm) {
  // With identical motion the DTW path is the diagonal, so GMC = mean_t ‖F[t]‖² over t < T-1.
  auto group = duet(true, 4);
  group[1] = group[0];
  const auto f = per_frame_log_kinetic(group, kDt)[0];
  EXPECT_NEAR(group_motion_correlation(group, kDt), f.square().sum(1).mean().item<double>(), 1e-9);
}

TEST(GroupKineticFeatures, AreTheLogOfDancerAveragedKineticTerms) {
  const auto group = duet(false, 5);
  const auto features = group_kinetic_features(group, kDt);
  ASSERT_EQ(features.sizes(), (std::vector<int64_t>{72}));
  const auto expected = torch::log1p(
      1.5 * 0.5 * (kinetic_features(group[0], {kDt, 1, false}) + kinetic_features(group[1], {kDt, 1, false})));
  EXPECT_LT((features - expected).abs().max().item<double>(), 1e-12);
}

TEST(Gmr, SameKindOfDanceIsCloserThanAnotherKind) {
  std::vector<torch::Tensor> reference, similar, frantic;
  for (int i = 0; i < 12; ++i) {
    reference.push_back(group_kinetic_features(duet(false, 100 + i), kDt));
    similar.push_back(group_kinetic_features(duet(false, 200 + i), kDt));
    frantic.push_back(group_kinetic_features(duet(false, 300 + i, 1.2), kDt));
  }
  const auto ref = torch::stack(reference);
  const double same_kind = compare_feature_sets(torch::stack(similar), ref).frechet;
  const double other_kind = compare_feature_sets(torch::stack(frantic), ref).frechet;
  EXPECT_NEAR(compare_feature_sets(ref, ref).frechet, 0.0, 1e-8);
  EXPECT_GT(other_kind, 3.0 * same_kind);
}

TEST(GmcCodancers, IsTheMeanOffDiagonalPearsonSimilarityTimes100) {
  // With identity statistics: a = (1, 2, 3) and b = (1, 3, 2) have r = 0.5 -> (1 + 0.5)/2 = 0.75.
  const ReferenceStatistics identity{torch::zeros({3}, torch::kFloat64), torch::ones({3}, torch::kFloat64)};
  const auto pair = torch::tensor({1.0, 2.0, 3.0, 1.0, 3.0, 2.0}, torch::kFloat64).reshape({2, 3});
  EXPECT_NEAR(group_motion_correlation_codancers(pair, identity), 75.0, 1e-9);
  const auto same = torch::tensor({1.0, 2.0, 3.0, 2.0, 4.0, 6.0}, torch::kFloat64).reshape({2, 3});
  EXPECT_NEAR(group_motion_correlation_codancers(same, identity), 100.0, 1e-9);
  const auto opposite = torch::tensor({1.0, 2.0, 3.0, 3.0, 2.0, 1.0}, torch::kFloat64).reshape({2, 3});
  EXPECT_NEAR(group_motion_correlation_codancers(opposite, identity), 0.0, 1e-9);
}

}  // namespace
}  // namespace troupe::eval
