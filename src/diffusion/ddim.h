#pragma once
// DDIM sampling (Song et al.) for a model that predicts x0, with an optional constraint applied
// to every intermediate sample (TCDiff writes the given trajectory back, Eq. 8).
#include <torch/torch.h>

#include <functional>

#include "diffusion/schedule.h"

namespace troupe::diffusion {

// x0 prediction from (x_t, t) where t is one integer time for the whole batch.
using X0Predictor = std::function<torch::Tensor(const torch::Tensor& x_t, int64_t t)>;
// Applied to x_T and after every step, e.g. overwriting conditioning channels. `t` is the
// diffusion time x is at (T - 1 for x_T, then each step's next time), -1 for the final x0, so a
// constraint can noise known values to the level of x (inpainting).
using Constraint = std::function<torch::Tensor(const torch::Tensor& x, int64_t t)>;

struct DdimOptions {
  int64_t steps = 50;
  double eta = 1.0;  // 0: deterministic DDIM; 1 with all steps: DDPM's posterior noise
};

// Starts from N(0, I) noise of `shape` (from the global torch generator: seed it for
// reproducible samples) and returns the final x0.
torch::Tensor ddim_sample(const NoiseSchedule& schedule, const X0Predictor& predict, at::IntArrayRef shape,
                          const DdimOptions& options, const Constraint& constrain = nullptr,
                          const torch::TensorOptions& tensor_options = torch::kFloat32);

}  // namespace troupe::diffusion
