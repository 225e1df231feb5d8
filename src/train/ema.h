#pragma once
// Exponential moving average of a model's weights (beta 0.9999 in the official training), the
// weights that sampling uses.
#include <torch/torch.h>

namespace troupe::train {

class Ema {
 public:
  // Starts from a copy of `model`'s current parameters and buffers.
  Ema(const torch::nn::Module& model, double beta);
  // shadow <- beta * shadow + (1 - beta) * current, for every parameter; buffers are copied.
  void update(const torch::nn::Module& model);
  // Writes the averaged weights into `model` (same architecture).
  void copy_to(torch::nn::Module& model) const;

 private:
  double beta_;
  std::vector<torch::Tensor> parameters_, buffers_;
};

}  // namespace troupe::train
