#include "eval/frechet.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace troupe::eval {
namespace {

// n samples whose sample mean and unbiased sample covariance are exactly `mean` and `cov`:
// whiten random draws, then colour them with the Cholesky factor.
torch::Tensor samples_with_moments(const torch::Tensor& mean, const torch::Tensor& cov, int64_t n, int seed) {
  torch::manual_seed(seed);
  auto z = torch::randn({n, mean.size(0)}, torch::kFloat64);
  z -= z.mean(0);
  const auto whitening = torch::linalg::inv(torch::linalg::cholesky(torch::cov(z.t()))).t();
  return mean + torch::matmul(torch::matmul(z, whitening), torch::linalg::cholesky(cov).t());
}

TEST(Frechet, IdenticalSetsAreAtDistanceZero) {
  torch::manual_seed(4);
  const auto x = torch::randn({200, 8}, torch::kFloat64) * torch::linspace(0.1, 3.0, 8, torch::kFloat64);
  EXPECT_NEAR(frechet_distance(x, x), 0.0, 1e-9);
  // Singular covariances (fewer samples than dimensions) are fine too.
  const auto few = torch::randn({5, 12}, torch::kFloat64);
  EXPECT_NEAR(frechet_distance(few, few), 0.0, 1e-9);
}

TEST(Frechet, NonCommutingGaussiansMatchTheAnalyticValue) {
  // For 2x2 PSD products, tr sqrt(Σ1Σ2) = sqrt(tr(Σ1Σ2) + 2 sqrt(det Σ1 det Σ2)).
  const auto m1 = torch::tensor({0.0, 0.0}, torch::kFloat64), m2 = torch::tensor({1.0, -1.0}, torch::kFloat64);
  const auto c1 = torch::tensor({2.0, 0.5, 0.5, 1.0}, torch::kFloat64).reshape({2, 2});
  const auto c2 = torch::tensor({1.0, -0.3, -0.3, 0.5}, torch::kFloat64).reshape({2, 2});
  const double det1 = 2.0 * 1.0 - 0.25, det2 = 0.5 - 0.09;
  const double tr12 = torch::matmul(c1, c2).trace().item<double>();
  const double expected = 2.0 + 3.0 + 1.5 - 2.0 * std::sqrt(tr12 + 2.0 * std::sqrt(det1 * det2));
  EXPECT_NEAR(frechet_distance_from_moments(m1, c1, m2, c2), expected, 1e-12);
  EXPECT_NEAR(frechet_distance(samples_with_moments(m1, c1, 50, 1), samples_with_moments(m2, c2, 80, 2)), expected,
              1e-9);
}

TEST(Frechet, DiagonalGaussiansMatchTheAnalyticValue) {
  // Commuting covariances: FD = ‖μ1-μ2‖² + Σ (σ1 - σ2)².
  const auto s1 = torch::tensor({1.0, 2.0, 0.5, 3.0}, torch::kFloat64);
  const auto s2 = torch::tensor({2.0, 2.0, 1.5, 1.0}, torch::kFloat64);
  const auto m1 = torch::tensor({0.0, 1.0, 0.0, 0.0}, torch::kFloat64);
  const auto m2 = torch::tensor({0.0, 0.0, 2.0, 0.0}, torch::kFloat64);
  const double expected = 1.0 + 4.0 + (1.0 + 0.0 + 1.0 + 4.0);
  EXPECT_NEAR(frechet_distance(samples_with_moments(m1, torch::diag(s1 * s1), 30, 3),
                               samples_with_moments(m2, torch::diag(s2 * s2), 30, 4)),
              expected, 1e-9);
}

TEST(Diversity, MeanPairwiseDistanceOfThreeCollinearPoints) {
  const auto x = torch::tensor({0.0, 0.0, 3.0, 4.0, 6.0, 8.0}, torch::kFloat64).reshape({3, 2});
  EXPECT_NEAR(mean_pairwise_distance(x), (5.0 + 10.0 + 5.0) / 3.0, 1e-12);
}

TEST(Normalisation, UsesReferenceStatisticsOnly) {
  const auto reference = torch::tensor({1.0, 10.0, 3.0, 30.0}, torch::kFloat64).reshape({2, 2});
  const auto stats = reference_statistics(reference);
  // Population std: |3 - 1|/2 = 1 and |30 - 10|/2 = 10.
  EXPECT_NEAR(stats.std[0].item<double>(), 1.0, 1e-9);
  EXPECT_NEAR(stats.std[1].item<double>(), 10.0, 1e-9);
  const auto z = normalise(torch::tensor({{4.0, 40.0}}, torch::kFloat64), stats);
  EXPECT_NEAR(z[0][0].item<double>(), 2.0, 1e-9);
  EXPECT_NEAR(z[0][1].item<double>(), 2.0, 1e-9);
}

TEST(CompareFeatureSets, ReportsDistanceDiversityAndSingularity) {
  torch::manual_seed(5);
  const auto reference = torch::randn({40, 3}, torch::kFloat64) * 5.0 + 2.0;
  const auto same = compare_feature_sets(reference, reference);
  EXPECT_NEAR(same.frechet, 0.0, 1e-9);
  EXPECT_NEAR(same.diversity_generated, same.diversity_reference, 1e-12);
  EXPECT_FALSE(same.singular_covariance);
  const auto shifted = compare_feature_sets(reference + 5.0, reference);
  // A shift of 5 in every dimension is 5/σ_d after normalisation: FD = Σ (5/σ_d)².
  const auto sigma = reference.std(0, false);
  EXPECT_NEAR(shifted.frechet, (25.0 / sigma.square()).sum().item<double>(), 1e-6);
  EXPECT_TRUE(compare_feature_sets(reference.slice(0, 0, 3), reference).singular_covariance);
  EXPECT_THROW(compare_feature_sets(reference.slice(0, 0, 1), reference), Error);
}

}  // namespace
}  // namespace troupe::eval
