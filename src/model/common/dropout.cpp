#include "model/common/dropout.h"

#include <ATen/Parallel.h>

#include <cmath>
#include <sstream>

#include "core/error.h"
#include "core/vector_clones.h"
#include "model/common/batch_shard.h"
#include "model/common/dropout_mask.h"
#include "model/common/ops.h"

namespace troupe::model {

namespace {

// The parameters come by value: a float the stores to out might alias would have to be
// reloaded for every element, and the loop would not vectorise.
TROUPE_VECTOR_CLONES
void fill_mask(const MaskParameters mask, int64_t begin, int64_t end, float* out) {
  for (int64_t i = begin; i < end; ++i) out[i] = mask.at(i);
}

TROUPE_VECTOR_CLONES
void multiply_by_mask(const MaskParameters mask, int64_t begin, int64_t end, const float* x, float* out) {
  for (int64_t i = begin; i < end; ++i) out[i] = x[i] * mask.at(i);
}

// x * mask for a contiguous CPU float x, in one pass.
torch::Tensor times_mask(const torch::Tensor& x, const MaskParameters& mask) {
  auto out = torch::empty_like(x);
  const float* in = x.data_ptr<float>();
  float* data = out.data_ptr<float>();
  at::parallel_for(0, x.numel(), 1 << 16, [&](int64_t begin, int64_t end) {
    multiply_by_mask(mask, begin, end, in, data);
  });
  return out;
}

// y = x * mask without a mask tensor: the backward pass regenerates the mask from the seed
// (dy/dx = mask) instead of keeping one as large as x (72 MB for a paper-size batch of
// attention weights).
class SeededDropout : public torch::autograd::Function<SeededDropout> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x, double p, int64_t seed,
                               int64_t first) {
    ctx->saved_data["p"] = p;
    ctx->saved_data["seed"] = seed;
    ctx->saved_data["first"] = first;
    return times_mask(x.contiguous(), MaskParameters(p, static_cast<uint32_t>(seed), first));
  }
  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx,
                                               torch::autograd::tensor_list grad_outputs) {
    const MaskParameters mask(ctx->saved_data["p"].toDouble(), static_cast<uint32_t>(ctx->saved_data["seed"].toInt()),
                              ctx->saved_data["first"].toInt());
    return {times_mask(grad_outputs[0].contiguous(), mask), torch::Tensor(), torch::Tensor(), torch::Tensor()};
  }
};

}  // namespace

DropoutImpl::DropoutImpl(double p) : p_(p) {
  if (!(p >= 0.0 && p < 1.0)) {
    std::ostringstream problem;
    problem << "dropout probability must be in [0, 1), got " << p;
    throw Error(problem.str());
  }
}

torch::Tensor DropoutImpl::forward(const torch::Tensor& x) {
  if (!is_training() || p_ == 0.0) return x;
  if (!ops::counter_based_dropout(x)) return torch::dropout(x, p_, true);  // GPUs draw masks fast already
  return apply_dropout(x, p_, draw_dropout_seed(), shard_first_element(x));
}

uint32_t draw_dropout_seed() {
  return static_cast<uint32_t>(torch::randint(int64_t{1} << 32, {1}, torch::kLong).item<int64_t>());
}

torch::Tensor dropout_mask(const torch::Tensor& x, double p, uint32_t seed, int64_t first) {
  auto mask = torch::empty(x.sizes(), torch::kFloat);
  const MaskParameters parameters(p, seed, first);
  float* data = mask.data_ptr<float>();
  at::parallel_for(0, mask.numel(), 1 << 16, [&](int64_t begin, int64_t end) {
    fill_mask(parameters, begin, end, data);
  });
  return mask;
}

torch::Tensor apply_dropout(const torch::Tensor& x, double p, uint32_t seed, int64_t first) {
  if (x.scalar_type() == torch::kFloat) return SeededDropout::apply(x, p, static_cast<int64_t>(seed), first);
  return x * dropout_mask(x, p, seed, first).to(x.scalar_type());
}

}  // namespace troupe::model
