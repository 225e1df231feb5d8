#pragma once
// The group metrics as aioz-ai/GCD's eval code computes them (metrics.md §4.1, §4.2). Groups are
// joint positions (C dancers, T, J, 3), Y-UP metres (motion::zup_to_yup_points).
#include <torch/torch.h>

#include <utility>
#include <vector>

#include "eval/features.h"
#include "eval/frechet.h"

namespace troupe::eval {

// GCD's group kinetic settings: Δt = 1/30, fixed acceleration; w = 1 for GMR, 2 for GMC.
KineticOptions gmr_kinetic_options(double frame_time);
KineticOptions gmc_kinetic_options(double frame_time);

// §4.1: the 72-d GMR vector of one group, joint-major [log(1+1.5·K_h), log(1+1.5·K_v), log(1+1.5·E)]
// with K and E averaged over all dancers and frames. GMR is then the Fréchet distance of these
// vectors between generated and reference groups with reference z-scoring (compare_feature_sets).
torch::Tensor group_kinetic_features(const torch::Tensor& group_yup, double frame_time);

// §4.2 step 1: per-frame log(1+1.5·x) kinetic terms of each dancer, (C, T-1, 3J).
torch::Tensor per_frame_log_kinetic(const torch::Tensor& group_yup, double frame_time);

// §4.2 step 2, dtaidistance's warping_paths + best_path: DTW of two (T, D) sequences under squared
// Euclidean local cost, no window; the path from (0, 0) to (Ta-1, Tb-1), ties preferring the
// diagonal, then the step in the first sequence.
std::vector<std::pair<int64_t, int64_t>> dtw_path(const torch::Tensor& a, const torch::Tensor& b);

// §4.2: GMC of one group = mean over unordered dancer pairs of the mean plain dot product
// F_i[t1]·F_j[t2] along the DTW path of their global joint positions, over path pairs with
// t1, t2 < T-1 (the path index is used as the feature row, GCD's off-by-one kept).
double group_motion_correlation(const torch::Tensor& group_yup, double frame_time);

// The CoDancers variant of GMC (§4.2; XulongT/CoDancers:utils/gpt_metrics.py), reported under its
// own name: the dancers' single-dancer kinetic vectors (C, d), z-scored with the reference
// statistics, their Pearson correlation matrix mapped to (r+1)/2, off-diagonal mean, ×100.
double group_motion_correlation_codancers(const torch::Tensor& dancer_kinetic, const ReferenceStatistics& reference);

}  // namespace troupe::eval
