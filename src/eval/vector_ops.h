#pragma once
// Row-wise vector helpers shared by the metric files: the last axis holds the vector.
#include <torch/torch.h>

namespace troupe::eval {

inline torch::Tensor row_dot(const torch::Tensor& a, const torch::Tensor& b) { return (a * b).sum(-1); }
inline torch::Tensor row_norm(const torch::Tensor& a) {
  return torch::linalg::vector_norm(a, 2, {-1}, false, c10::nullopt);
}

}  // namespace troupe::eval
