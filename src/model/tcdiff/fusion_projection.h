#pragma once
// Fusion Projection (paper §3.3, Fig. 3): turns the C individual dancers of each frame into
// one group agent, so every dancer's features carry the whole group before the transformer.
//
// Padding dancers (model/dancer_mask.h): the paper's MLP mixes the C slots by construction, so
// their tokens are zeroed before it: a real dancer's output then sees the same (zero) input in
// those slots whatever the padding holds (the padding slots' own outputs are never used: the
// transformer masks them as keys). The count-agnostic group mean is over the real dancers.
#include <torch/torch.h>

#include "model/tcdiff/config.h"

namespace troupe::tcdiff {

class FusionProjectionImpl : public torch::nn::Module {
 public:
  explicit FusionProjectionImpl(const TcdiffConfig& config);
  // tokens (B, C, S, d), present (B, C) bool or undefined -> (B, C, S, d)
  torch::Tensor forward(const torch::Tensor& tokens, const torch::Tensor& present = {});

 private:
  FusionMode mode_;
  int64_t dancers_;
  // Paper: Linear(C d -> H), ReLU, Linear(H -> H), ReLU, Linear(H -> C d) over the dancers of a
  // frame side by side. Count-agnostic: the same three layers over [dancer d | group mean] -> d.
  torch::nn::Sequential mlp_{nullptr};
};
TORCH_MODULE(FusionProjection);

}  // namespace troupe::tcdiff
