#pragma once
// Helpers shared by the DBN tests: random inputs for the tiny config and a closeness check.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <string>

#include "model/dbn/navigator.h"

namespace troupe::dbn::testing {

inline void expect_close(const torch::Tensor& a, const torch::Tensor& b, double tol, const std::string& what = "") {
  ASSERT_EQ(a.sizes(), b.sizes()) << what;
  const double err = (a - b).abs().max().item<double>();
  EXPECT_LE(err, tol) << what << ": max abs error " << err;
}

inline double max_abs_difference(const torch::Tensor& a, const torch::Tensor& b) {
  return (a - b).abs().max().item<double>();
}

// A freshly initialized tiny model in eval mode (no dropout), seeded for reproducibility.
inline DanceBeatNavigator tiny_model(uint64_t seed = 0) {
  torch::manual_seed(seed);
  DanceBeatNavigator model(DbnConfig::tiny());
  model->eval();
  return model;
}

inline torch::Tensor random_trajectories(int64_t batch, int64_t dancers, int64_t frames) {
  return torch::rand({batch, dancers, frames, 2}) * 2 - 1;
}

inline torch::Tensor random_music(int64_t batch, int64_t frames, const DbnConfig& config) {
  return torch::randn({batch, frames, config.music_dim});
}

}  // namespace troupe::dbn::testing
