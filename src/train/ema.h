#pragma once
// Exponential moving average of a model's weights (beta 0.9999 in the official training), the
// weights that sampling uses.
#include <torch/torch.h>

#include <string>
#include <vector>

namespace troupe::train {

class Ema {
 public:
  // Starts from a copy of `model`'s current parameters and buffers.
  Ema(const torch::nn::Module& model, double beta);
  // shadow <- beta * shadow + (1 - beta) * current, for every parameter; buffers are copied.
  void update(const torch::nn::Module& model) { update(model, beta_); }
  // The same with another beta for this one update (a warm-up schedule).
  void update(const torch::nn::Module& model, double beta);
  // Writes the averaged weights into `model` (same architecture).
  void copy_to(torch::nn::Module& model) const;

  // The averaged tensors under "<key>.p<i>" / "<key>.b<i>", for checkpoints and resume. load
  // throws troupe::Error when the stored tensors do not fit this EMA's model.
  void save(torch::serialize::OutputArchive& archive, const std::string& key = "ema") const;
  void load(torch::serialize::InputArchive& archive, const std::string& key = "ema");

 private:
  double beta_;
  std::vector<torch::Tensor> parameters_, buffers_;
};

}  // namespace troupe::train
