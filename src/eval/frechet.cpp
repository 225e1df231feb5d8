#include "eval/frechet.h"

#include <limits>

#include "core/error.h"

namespace troupe::eval {

namespace {

torch::Tensor as_sample_set(const torch::Tensor& samples, const char* what) {
  if (samples.dim() != 2) throw Error(std::string(what) + ": expected a (samples, dims) feature set");
  if (samples.size(0) < 2) throw Error(std::string(what) + ": needs at least 2 samples");
  return samples.to(torch::kFloat64);
}

// Eigenvalues of a symmetric PSD matrix within round-off of zero (below d·ε·λ_max, numpy's
// matrix_rank tolerance) set to exactly 0: their square roots would otherwise turn ±1e-16 noise
// into 1e-8-sized terms, which matters for the singular covariances of small sample sets.
torch::Tensor without_round_off(const torch::Tensor& eigenvalues) {
  const double tolerance =
      eigenvalues.size(0) * std::numeric_limits<double>::epsilon() * eigenvalues.abs().max().item<double>();
  return torch::where(eigenvalues > tolerance, eigenvalues, torch::zeros_like(eigenvalues));
}

// Square root of a symmetric PSD matrix from its eigendecomposition.
torch::Tensor symmetric_sqrt(const torch::Tensor& matrix) {
  const auto [eigenvalues, eigenvectors] = torch::linalg::eigh(matrix, "L");
  return torch::matmul(eigenvectors * without_round_off(eigenvalues).sqrt().unsqueeze(0), eigenvectors.t());
}

torch::Tensor symmetrised(const torch::Tensor& m) { return 0.5 * (m + m.t()); }

}  // namespace

ReferenceStatistics reference_statistics(const torch::Tensor& reference, double eps) {
  const auto g = as_sample_set(reference, "reference features");
  return {g.mean(0), g.std(0, /*unbiased=*/false) + eps};
}

torch::Tensor normalise(const torch::Tensor& features, const ReferenceStatistics& statistics) {
  return (features.to(torch::kFloat64) - statistics.mean) / statistics.std;
}

double frechet_distance_from_moments(const torch::Tensor& mean_a, const torch::Tensor& cov_a,
                                     const torch::Tensor& mean_b, const torch::Tensor& cov_b) {
  const auto s1 = symmetric_sqrt(symmetrised(cov_a.to(torch::kFloat64)));
  const auto m = symmetrised(torch::matmul(torch::matmul(s1, cov_b.to(torch::kFloat64)), s1));
  const auto trace_sqrt = without_round_off(torch::linalg::eigvalsh(m, "L")).sqrt().sum();
  const auto mean_term = (mean_a - mean_b).to(torch::kFloat64).square().sum();
  return (mean_term + cov_a.trace() + cov_b.trace() - 2.0 * trace_sqrt).item<double>();
}

double frechet_distance(const torch::Tensor& a, const torch::Tensor& b) {
  const auto x = as_sample_set(a, "Fréchet distance"), y = as_sample_set(b, "Fréchet distance");
  if (x.size(1) != y.size(1)) throw Error("Fréchet distance: the two feature sets differ in dimension");
  // torch::cov divides by n-1, as numpy's cov(rowvar=False) (§2.3 step 4).
  return frechet_distance_from_moments(x.mean(0), torch::cov(x.t()), y.mean(0), torch::cov(y.t()));
}

double mean_pairwise_distance(const torch::Tensor& samples) {
  const auto x = as_sample_set(samples, "diversity");
  const int64_t n = x.size(0);
  // Sum over i < j = half the sum over the full distance matrix, whose diagonal is 0.
  return (torch::cdist(x, x).sum() / (n * (n - 1))).item<double>();
}

FeatureComparison compare_feature_sets(const torch::Tensor& generated, const torch::Tensor& reference, double eps) {
  const auto statistics = reference_statistics(reference, eps);
  const auto x = normalise(generated, statistics), g = normalise(reference, statistics);
  FeatureComparison c;
  c.frechet = frechet_distance(x, g);
  c.diversity_generated = mean_pairwise_distance(x);
  c.diversity_reference = mean_pairwise_distance(g);
  c.generated_samples = x.size(0);
  c.reference_samples = g.size(0);
  c.singular_covariance = std::min(x.size(0), g.size(0)) <= x.size(1);
  return c;
}

}  // namespace troupe::eval
