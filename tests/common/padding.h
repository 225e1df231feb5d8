#pragma once
// Padding dancers for the masking tests: a (B, C) mask and inputs whose padding holds other
// values, for "whatever the padding holds, real dancers see the same" checks.
#include <torch/torch.h>

#include <vector>

namespace troupe::testing {

// Sample 0: dancers 0-2 real, 3 padding; sample 1: dancers 0-1 real, 2-3 padding.
inline torch::Tensor mixed_mask() {
  return torch::tensor({true, true, true, false, true, true, false, false}).view({2, 4});
}

// present (B, C) viewed to broadcast over x (B, C, ...).
inline torch::Tensor broadcast_mask(const torch::Tensor& present, const torch::Tensor& x) {
  auto shape = std::vector<int64_t>(static_cast<size_t>(x.dim()), 1);
  shape[0] = present.size(0);
  shape[1] = present.size(1);
  return present.view(shape);
}

// x (B, C, ...) with other (random, finite) values in the padding dancers' entries.
inline torch::Tensor with_other_padding(const torch::Tensor& x, const torch::Tensor& present) {
  return torch::where(broadcast_mask(present, x), x, torch::randn_like(x) * 5 + 3);
}

// x with the padding dancers' entries zeroed, to compare the real dancers' part.
inline torch::Tensor real_only(const torch::Tensor& x, const torch::Tensor& present) {
  return torch::where(broadcast_mask(present, x), x, torch::zeros_like(x));
}

}  // namespace troupe::testing
