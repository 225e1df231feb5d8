#pragma once
// Footwork Adaptor (paper §3.3, Eq. 6-7): refines the raw motion r from the decoder with
// ConcatSquashLinear layers conditioned on the diffusion time, the music and each dancer's own
// trajectory displacement between adjacent frames; the lower body of the adapted motion a
// replaces the raw one: x0 = r_upper (+) a_lower.
#include <torch/torch.h>

#include <vector>

#include "model/tcdiff/config.h"

namespace troupe::tcdiff {

// The channels of the 151-d vector that count as "lower body" (the paper does not list them):
// the 4 foot contacts, the root height and the 6D rotations of the pelvis, hips, knees, ankles
// and feet (joints 0, 1, 2, 4, 5, 7, 8, 10, 11; the official masks.py list). The floor
// trajectory (channels 4, 5) is given, never predicted.
std::vector<int64_t> lower_body_channels();

// ConcatSquashLinear: Linear(x) * sigmoid(Gate(ctx)) + Bias(ctx).
class ConcatSquashLinearImpl : public torch::nn::Module {
 public:
  ConcatSquashLinearImpl(int64_t in, int64_t out, int64_t context);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& context);

 private:
  torch::nn::Linear layer_{nullptr}, gate_{nullptr}, bias_{nullptr};
};
TORCH_MODULE(ConcatSquashLinear);

class FootworkAdaptorImpl : public torch::nn::Module {
 public:
  explicit FootworkAdaptorImpl(const TcdiffConfig& config);
  // raw (B, C, S, 151), time (B, d), music (B, S, d) tokens, trajectory (B, C, S, 2) clean
  // normalized root x, y -> x0 (B, C, S, 151) with the lower body adapted.
  torch::Tensor forward(const torch::Tensor& raw, const torch::Tensor& time, const torch::Tensor& music,
                        const torch::Tensor& trajectory);

 private:
  // The context of Eq. 6, to_context([time ; music ; embedded displacement]) per token, as the sum
  // of to_context's three column blocks applied to their parts: the time once per sample, the
  // music once per frame, and the displacement through the embedding and its block folded into
  // one 2 -> d_ctx map. The same linear map without a (B, C, S, 3d) concatenation and a 3d-wide
  // product per token, which made the adaptor markedly slower in bf16 and fp32
  // (docs/tcdiff_kernels.md, "Footwork Adaptor").
  // time (B, d), music (B, S, d), displacement (B, C, S, 2) -> (B, C, S, d_ctx)
  torch::Tensor context_of(const torch::Tensor& time, const torch::Tensor& music, const torch::Tensor& displacement);

  torch::nn::Linear displacement_embedding_{nullptr}, to_context_{nullptr}, input_{nullptr};
  torch::nn::ModuleList layers_{nullptr};
  torch::Tensor lower_body_;  // (59,) channel indices, a buffer so it follows the module's device
};
TORCH_MODULE(FootworkAdaptor);

}  // namespace troupe::tcdiff
