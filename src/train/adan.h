#pragma once
// Adan (Xie et al. 2022), the optimizer the official TCDiff trains its denoiser with
// (tcdiff_reference.md §3.7): Nesterov-style momentum from gradient differences.
//
//   d_k = g_k - g_{k-1}   (d_1 = 0)
//   m  <- (1 - b1) m + b1 g              v <- (1 - b2) v + b2 d
//   n  <- (1 - b3) n + b3 (g + (1 - b2) d)^2
//   theta <- (theta - lr (m^ + (1 - b2) v^) / (sqrt(n^) + eps)) / (1 + wd lr)
//
// with b = (0.02, 0.08, 0.01) in the "1 - beta" convention and hats the bias-corrected
// averages. Unlike EDGE's copy, the first step already moves the weights (EDGE's first step only
// decays them).
#include <torch/torch.h>

#include <string>
#include <vector>

namespace troupe::train {

struct AdanOptions {
  double lr = 5e-5;
  double b1 = 0.02, b2 = 0.08, b3 = 0.01;
  double eps = 1e-8;
  double weight_decay = 0.02;
};

class Adan {
 public:
  Adan(std::vector<torch::Tensor> parameters, AdanOptions options);

  // One update from the parameters' current .grad(); parameters without a gradient are skipped.
  void step();
  void zero_grad();
  int64_t steps() const { return step_; }
  void set_learning_rate(double lr) { options_.lr = lr; }  // for a schedule, before step()

  // Optimizer state (step count, moments, previous gradients) for checkpoints and resume.
  void save(torch::serialize::OutputArchive& archive, const std::string& key = "adan") const;
  void load(torch::serialize::InputArchive& archive, const std::string& key = "adan");

 private:
  struct State {
    torch::Tensor m, v, n, previous_grad;
  };
  std::vector<torch::Tensor> parameters_;
  std::vector<State> states_;
  AdanOptions options_;
  int64_t step_ = 0;
};

}  // namespace troupe::train
