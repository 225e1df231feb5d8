#pragma once
// Ground-truth normalisation, the Fréchet distance and diversity (metrics.md §2.3, §2.4).
// Feature sets are (n samples, d) tensors; all arithmetic is float64.
#include <torch/torch.h>

namespace troupe::eval {

// Per-dimension statistics of the ground-truth set only (§2.3 step 2): population std + eps.
struct ReferenceStatistics {
  torch::Tensor mean;  // (d)
  torch::Tensor std;   // (d), ddof = 0, plus eps
};

// §2.3: eps = 1e-10 in mint, GCD and Bailando.
constexpr double kStdEpsilon = 1e-10;

ReferenceStatistics reference_statistics(const torch::Tensor& reference, double eps = kStdEpsilon);
torch::Tensor normalise(const torch::Tensor& features, const ReferenceStatistics& statistics);

// Fréchet distance between the Gaussians fitted to two sample sets (unbiased covariances):
// ‖μ1-μ2‖² + tr Σ1 + tr Σ2 - 2 tr (Σ1Σ2)^{1/2}, with tr (Σ1Σ2)^{1/2} = Σ √λ(S1 Σ2 S1), S1 = Σ1^{1/2}
// from a symmetric eigendecomposition (§2.3's recommended method). Needs n >= 2 per set.
double frechet_distance(const torch::Tensor& a, const torch::Tensor& b);
// The same from the moments directly.
double frechet_distance_from_moments(const torch::Tensor& mean_a, const torch::Tensor& cov_a,
                                     const torch::Tensor& mean_b, const torch::Tensor& cov_b);

// Div (§2.4): the mean L2 distance over all unordered pairs of samples.
double mean_pairwise_distance(const torch::Tensor& samples);

// FID and Div of a generated set against a reference set, both normalised with the reference
// statistics (§2.3 steps 1-5, §2.4).
struct FeatureComparison {
  double frechet = 0;
  double diversity_generated = 0;
  double diversity_reference = 0;
  int64_t generated_samples = 0;
  int64_t reference_samples = 0;
  // A covariance from n <= d samples is singular (§2.3); the distance is still defined.
  bool singular_covariance = false;
};
FeatureComparison compare_feature_sets(const torch::Tensor& generated, const torch::Tensor& reference,
                                       double eps = kStdEpsilon);

}  // namespace troupe::eval
