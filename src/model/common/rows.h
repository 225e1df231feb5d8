#pragma once
// Per-row layers (linear layers and MLPs of them) applied to (..., F) tensors as one (rows, F)
// matrix. libtorch 1.13 runs a linear layer on a 3-d input as a matmul followed by a separate
// pass adding the bias; on a 2-d input it makes one addmm, which adds the bias inside the
// product. For the DBN's 500 tokens of width 64 that extra pass costs about as much as the
// product itself.
#include <torch/torch.h>

namespace troupe::model {

// layer: a module holder whose forward maps (rows, F) -> (rows, F'). Returns (..., F').
template <typename Layer>
torch::Tensor apply_to_rows(Layer& layer, const torch::Tensor& x) {
  auto sizes = x.sizes().vec();
  const auto y = layer->forward(x.reshape({-1, sizes.back()}));
  sizes.back() = y.size(-1);
  return y.view(sizes);
}

}  // namespace troupe::model
