#pragma once
// Dropout with a counter-based mask: element i is kept unless hash(seed, i) falls below
// p * 2^32, so a mask costs a few integer operations per element and vectorises, where
// libtorch 1.13's CPU bernoulli_ draws every element from a serial generator (figures:
// docs/tcdiff_kernels.md, "Training: dropout and Adan").
// The seed is drawn from libtorch's default generator, so torch::manual_seed still fixes every
// mask, whatever the thread count. A drop-in for torch::nn::Dropout (no parameters, so
// checkpoints are unchanged): identity in eval mode, x * mask / (1 - p) in training.
#include <torch/torch.h>

#include <cstdint>

namespace troupe::model {

class DropoutImpl : public torch::nn::Cloneable<DropoutImpl> {
 public:
  explicit DropoutImpl(double p = 0.5);
  void reset() override {}
  torch::Tensor forward(const torch::Tensor& x);
  double probability() const { return p_; }

 private:
  double p_;
};
TORCH_MODULE(Dropout);

// A mask seed from libtorch's default generator, as forward() draws one.
uint32_t draw_dropout_seed();

// The mask itself: (shape of x) with 0 where dropped and 1 / (1 - p) where kept. 0 <= p < 1.
// `first`: x's first element in a larger mask of the same seed (a shard of a global batch,
// batch_shard.h); 0 for a mask of x alone.
torch::Tensor dropout_mask(const torch::Tensor& x, double p, uint32_t seed, int64_t first = 0);

// x * dropout_mask(x, p, seed, first) for a CPU tensor x, differentiable in x. For float32 the
// product is made in one pass and the backward pass regenerates the mask from the seed, so no
// tensor as large as x is kept for it.
torch::Tensor apply_dropout(const torch::Tensor& x, double p, uint32_t seed, int64_t first = 0);

}  // namespace troupe::model
