#include "model/common/ops.h"

#include <ATen/Parallel.h>

namespace troupe::ops {
namespace {

thread_local bool forced_reference = false;

bool all_cpu_of(torch::ScalarType dtype, std::initializer_list<const torch::Tensor*> tensors) {
  for (const auto* t : tensors) {
    if (!t->device().is_cpu() || t->scalar_type() != dtype) return false;
  }
  return true;
}
bool cpu_float32(std::initializer_list<const torch::Tensor*> tensors) { return all_cpu_of(torch::kFloat, tensors); }
bool cpu_bf16(std::initializer_list<const torch::Tensor*> tensors) { return all_cpu_of(torch::kBFloat16, tensors); }

// The kernels that skip autograd serve inference only.
bool inference() { return !torch::GradMode::is_enabled(); }

}  // namespace

ReferenceOnly::ReferenceOnly() : outer_(forced_reference) { forced_reference = true; }
ReferenceOnly::~ReferenceOnly() { forced_reference = outer_; }
bool reference_only() { return forced_reference; }

bool linear_on_onednn(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias) {
  return !forced_reference && inference() && torch::hasMKLDNN() && bias.defined() &&
         (cpu_bf16({&x, &weight}) || cpu_float32({&x, &weight}));
}

bool layer_norm_bf16_kernel(const torch::Tensor& x, int64_t normalized_dims, const torch::Tensor& weight,
                            const torch::Tensor& bias) {
  return !forced_reference && inference() && cpu_bf16({&x}) && normalized_dims == 1 && weight.defined() &&
         bias.defined();
}

bool rotate_pairs_kernel(const torch::Tensor& x, const torch::Tensor& cos, const torch::Tensor& sin) {
  const bool bf16_inference = x.scalar_type() == torch::kBFloat16 && inference();
  return !forced_reference && cpu_float32({&cos, &sin}) && x.is_cpu() &&
         (x.scalar_type() == torch::kFloat || bf16_inference);
}

bool blocked_attention_kernel(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v, bool training) {
  return !forced_reference && (cpu_float32({&q, &k, &v}) || (!training && inference() && cpu_bf16({&q, &k, &v})));
}

bool film_residual_kernel(const torch::Tensor& x, const torch::Tensor& y, const torch::Tensor& time) {
  return !forced_reference && inference() && x.dim() == 3 && y.sizes() == x.sizes() &&
         (cpu_float32({&x, &y, &time}) || cpu_bf16({&x, &y, &time}));
}

bool lstm_kernel(const torch::nn::LSTMOptions& options, bool training, const torch::Tensor& paths) {
  return !forced_reference && inference() && cpu_float32({&paths}) && options.batch_first() && options.bias() &&
         !options.bidirectional() && options.proj_size() == 0 && (options.dropout() == 0.0 || !training);
}

bool causal_attention_kernel(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                             const torch::Tensor& lag_bias) {
  return !forced_reference && cpu_float32({&q, &k, &v, &lag_bias});
}

bool every_frame_attention(bool training) { return !forced_reference && !training && inference(); }

bool split_over_threads(const torch::Device& device) {
  return !forced_reference && inference() && device.is_cpu() && !at::in_parallel_region();
}

bool counter_based_dropout(const torch::Tensor& x) { return x.device().is_cpu(); }

}  // namespace troupe::ops
