#include "eval/beat_alignment.h"

#include <algorithm>
#include <cmath>
#include <iterator>

#include "core/error.h"
#include "eval/vector_ops.h"

namespace troupe::eval {
namespace {

std::vector<int64_t> to_vector(const torch::Tensor& indices) {
  const auto flat = indices.to(torch::kInt64).contiguous();
  return {flat.data_ptr<int64_t>(), flat.data_ptr<int64_t>() + flat.numel()};
}

// Per-frame joint displacement lengths ‖p[t+1] - p[t]‖ for t = 0..T-2: (T-1, J).
torch::Tensor joint_displacements(const torch::Tensor& joints, const char* what) {
  if (joints.dim() != 3 || joints.size(-1) != 3) throw Error(std::string(what) + ": expected joints (T, J, 3)");
  return row_norm(torch::diff(joints.to(torch::kFloat64), 1, 0));
}

// Mean over `queries` of exp(-d²/(2σ²)), d = distance to the nearest of `targets`; 0 if either is empty.
double mean_gaussian_to_nearest(const std::vector<int64_t>& queries, const std::vector<int64_t>& targets,
                                double sigma) {
  if (queries.empty() || targets.empty()) return 0.0;
  const auto q = torch::tensor(queries, torch::kFloat64).unsqueeze(1);
  const auto t = torch::tensor(targets, torch::kFloat64).unsqueeze(0);
  const auto nearest = std::get<0>((q - t).abs().min(1));
  return torch::exp(-nearest.square() / (2 * sigma * sigma)).mean().item<double>();
}

// Indices into a length-n signal for positions i (any integer), mirrored as scipy's 'reflect'
// mode does: ... c b a | a b c ... | c b a ...
torch::Tensor reflect_indices(const torch::Tensor& positions, int64_t n) {
  const auto period = positions.remainder(2 * n);
  return torch::where(period >= n, 2 * n - 1 - period, period);
}

}  // namespace

std::vector<int64_t> beat_frames(const std::vector<double>& beat_times, double fps, int64_t num_frames) {
  std::vector<int64_t> frames;
  for (double t : beat_times) {
    const auto frame = static_cast<int64_t>(std::llround(t * fps));
    if (frame >= 0 && frame < num_frames) frames.push_back(frame);
  }
  return frames;
}

std::vector<int64_t> strict_local_minima(const torch::Tensor& signal, int64_t order) {
  const int64_t n = signal.size(0);
  const auto index = torch::arange(n, torch::kInt64);
  auto is_minimum = torch::ones({n}, torch::kBool);
  for (int64_t k = 1; k <= order; ++k) {
    const auto left = signal.index_select(0, (index - k).clamp(0, n - 1));
    const auto right = signal.index_select(0, (index + k).clamp(0, n - 1));
    is_minimum &= (signal < left) & (signal < right);
  }
  return to_vector(torch::nonzero(is_minimum).flatten());
}

torch::Tensor gaussian_smooth(const torch::Tensor& signal, double sigma) {
  const int64_t n = signal.size(0);
  const auto radius = static_cast<int64_t>(4.0 * sigma + 0.5);  // scipy: int(truncate * sigma + 0.5)
  const auto offsets = torch::arange(-radius, radius + 1, torch::kInt64);
  auto weights = torch::exp(-offsets.to(torch::kFloat64).square() / (2 * sigma * sigma));
  weights /= weights.sum();
  const auto taps = reflect_indices(torch::arange(n, torch::kInt64).unsqueeze(1) + offsets.unsqueeze(0), n);
  return (signal.to(torch::kFloat64).index({taps}) * weights).sum(1);
}

std::vector<int64_t> fact_motion_beats(const torch::Tensor& joints, int64_t order) {
  const auto envelope =
      torch::cat({torch::zeros({1}, torch::kFloat64), joint_displacements(joints, "beat alignment (FACT)").sum(1)});
  return strict_local_minima(envelope, order);
}

double beat_alignment_fact(const torch::Tensor& joints, const std::vector<int64_t>& music_beat_frames,
                           const FactBeatOptions& options) {
  return mean_gaussian_to_nearest(fact_motion_beats(joints, options.order), music_beat_frames, options.sigma);
}

std::vector<int64_t> bailando_motion_beats(const torch::Tensor& joints, double smoothing_sigma) {
  const auto kinetic_velocity = joint_displacements(joints, "beat alignment (Bailando)").mean(1);
  return strict_local_minima(gaussian_smooth(kinetic_velocity, smoothing_sigma), 1);
}

double beat_alignment_bailando(const torch::Tensor& joints, const std::vector<int64_t>& music_beat_frames,
                               const BailandoBeatOptions& options) {
  // Bailando truncates the music beat column to the T-1 samples of the velocity signal.
  const int64_t length = joints.size(0) - 1;
  std::vector<int64_t> music;
  std::copy_if(music_beat_frames.begin(), music_beat_frames.end(), std::back_inserter(music),
               [&](int64_t f) { return f < length; });
  return mean_gaussian_to_nearest(music, bailando_motion_beats(joints, options.smoothing_sigma), options.sigma);
}

}  // namespace troupe::eval
