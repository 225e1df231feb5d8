#include "eval/group.h"

#include <limits>

#include "core/error.h"

namespace troupe::eval {

namespace {

void require_group(const torch::Tensor& group, int64_t min_dancers, const char* what) {
  if (group.dim() != 4 || group.size(-1) != 3) throw Error(std::string(what) + ": expected a group (C, T, J, 3)");
  if (group.size(0) < min_dancers)
    throw Error(std::string(what) + ": needs at least " + std::to_string(min_dancers) + " dancers");
}

// GCD's compression of kinetic magnitudes (§4.1, §4.2).
torch::Tensor log_compress(const torch::Tensor& x) { return torch::log1p(1.5 * x); }

// Mean plain dot product of feature rows along a DTW path (§4.2 step 3).
double mean_dot_along_path(const torch::Tensor& f1, const torch::Tensor& f2,
                           const std::vector<std::pair<int64_t, int64_t>>& path) {
  const int64_t rows = f1.size(0);
  std::vector<int64_t> i1, i2;
  for (const auto& [t1, t2] : path)
    if (t1 < rows && t2 < rows) {
      i1.push_back(t1);
      i2.push_back(t2);
    }
  if (i1.empty()) return 0.0;
  const auto a = f1.index_select(0, torch::tensor(i1, torch::kInt64));
  const auto b = f2.index_select(0, torch::tensor(i2, torch::kInt64));
  return (a * b).sum(1).mean().item<double>();
}

}  // namespace

KineticOptions gmr_kinetic_options(double frame_time) { return {frame_time, 1, false}; }
KineticOptions gmc_kinetic_options(double frame_time) { return {frame_time, 2, false}; }

torch::Tensor group_kinetic_features(const torch::Tensor& group_yup, double frame_time) {
  require_group(group_yup, 1, "GMR features");
  const auto terms = kinetic_terms_per_frame(group_yup.to(torch::kFloat64), gmr_kinetic_options(frame_time));
  return log_compress(terms.mean(std::vector<int64_t>{0, 1})).flatten();
}

torch::Tensor per_frame_log_kinetic(const torch::Tensor& group_yup, double frame_time) {
  require_group(group_yup, 1, "GMC features");
  const auto terms = kinetic_terms_per_frame(group_yup.to(torch::kFloat64), gmc_kinetic_options(frame_time));
  return log_compress(terms).flatten(-2);
}

std::vector<std::pair<int64_t, int64_t>> dtw_path(const torch::Tensor& a, const torch::Tensor& b) {
  const int64_t n = a.size(0), m = b.size(0);
  const auto cost_tensor = torch::cdist(a.to(torch::kFloat64), b.to(torch::kFloat64)).square().contiguous();
  const double* cost = cost_tensor.data_ptr<double>();
  // D has a border row and column: D[0][0] = 0, the rest of the border ∞ (dtaidistance).
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> D((n + 1) * (m + 1), inf);
  const auto at = [&](int64_t i, int64_t j) -> double& { return D[i * (m + 1) + j]; };
  at(0, 0) = 0.0;
  for (int64_t i = 1; i <= n; ++i)
    for (int64_t j = 1; j <= m; ++j)
      at(i, j) = cost[(i - 1) * m + (j - 1)] + std::min({at(i - 1, j - 1), at(i - 1, j), at(i, j - 1)});
  // best_path: walk back from (n, m) by the argmin of (diagonal, up, left), first wins on ties.
  std::vector<std::pair<int64_t, int64_t>> path;
  int64_t i = n, j = m;
  path.emplace_back(i - 1, j - 1);
  while (i > 1 || j > 1) {
    const double diagonal = at(i - 1, j - 1), up = at(i - 1, j), left = at(i, j - 1);
    if (diagonal <= up && diagonal <= left) {
      --i;
      --j;
    } else if (up <= left) {
      --i;
    } else {
      --j;
    }
    path.emplace_back(i - 1, j - 1);
  }
  return {path.rbegin(), path.rend()};
}

double group_motion_correlation(const torch::Tensor& group_yup, double frame_time) {
  require_group(group_yup, 2, "GMC");
  const auto features = per_frame_log_kinetic(group_yup, frame_time);
  const auto positions = group_yup.to(torch::kFloat64).flatten(-2);  // (C, T, 3J) global positions
  const int64_t dancers = group_yup.size(0);
  double total = 0.0;
  int64_t pairs = 0;
  for (int64_t p = 0; p < dancers; ++p)
    for (int64_t q = p + 1; q < dancers; ++q, ++pairs)
      total += mean_dot_along_path(features[p], features[q], dtw_path(positions[p], positions[q]));
  return total / pairs;
}

double group_motion_correlation_codancers(const torch::Tensor& dancer_kinetic, const ReferenceStatistics& reference) {
  if (dancer_kinetic.dim() != 2 || dancer_kinetic.size(0) < 2)
    throw Error("GMC (CoDancers): expected kinetic vectors (C >= 2, d)");
  const int64_t dancers = dancer_kinetic.size(0);
  const auto similarity = (torch::corrcoef(normalise(dancer_kinetic, reference)) + 1.0) / 2.0;
  const auto off_diagonal = torch::eye(dancers, torch::kBool).logical_not();
  return 100.0 * similarity.index({off_diagonal}).mean().item<double>();
}

}  // namespace troupe::eval
