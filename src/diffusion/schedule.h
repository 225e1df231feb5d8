#pragma once
// The cosine noise schedule (Nichol & Dhariwal; s = 0.008) the denoiser is trained with.
#include <torch/torch.h>

namespace troupe::diffusion {

struct NoiseSchedule {
  torch::Tensor alphas_cumprod;  // (T,) float64: abar_t, the signal fraction left at step t

  // beta_i = clip(1 - abar(i+1)/abar(i), 0, 0.999) from f(t) = cos^2(((t/T + s)/(1 + s)) pi/2),
  // computed in float64 and rounded through float32 before the cumulative product, as the
  // reference implementation does (its abar values are what trained models expect).
  static NoiseSchedule cosine(int64_t steps);
  int64_t steps() const { return alphas_cumprod.size(0); }
  // abar at integer times t (any shape); t = -1 means "no noise" (abar = 1).
  torch::Tensor abar(const torch::Tensor& t) const;
};

// The DDIM time pairs (t, t') for `sampling_steps` steps over a `steps`-long schedule:
// t from steps-1 down, t' the next lower time, ending at t' = -1 (clean).
std::vector<std::pair<int64_t, int64_t>> ddim_time_pairs(int64_t steps, int64_t sampling_steps);

}  // namespace troupe::diffusion
