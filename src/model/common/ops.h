#pragma once
// The one place that chooses how the networks' operations run. Every layer with a fast CPU
// kernel (tcdiff/cpu_kernels.h, dbn/lstm_kernel.h, dbn/causal_attention_kernel.h, oneDNN, the
// per-thread splits of rows.h) asks here whether the kernel applies and otherwise runs its
// reference: the same operation in plain libtorch, which is also what other devices (CUDA) and
// dtypes run. The kernels compute the references' numbers (tests compare each, and the whole
// Denoiser and DBN both ways).
//
// ReferenceOnly forces the references on the current thread while it lives: for comparisons, and
// to see what a device without the kernels will compute.
#include <torch/torch.h>

#include <cstdint>

namespace troupe::ops {

class ReferenceOnly {
 public:
  ReferenceOnly();
  ~ReferenceOnly();
  ReferenceOnly(const ReferenceOnly&) = delete;
  ReferenceOnly& operator=(const ReferenceOnly&) = delete;

 private:
  bool outer_;
};
bool reference_only();  // inside a ReferenceOnly on this thread

// Multi-Dancer Transformer and music encoder (tcdiff/layers.h):
// A linear layer's inference on oneDNN (fp32) or as one addmm with its bias (bf16).
bool linear_on_onednn(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias);
// bf16 LayerNorm inference in one pass (layer_norm_bf16), over `normalized_dims` last dims.
bool layer_norm_bf16_kernel(const torch::Tensor& x, int64_t normalized_dims, const torch::Tensor& weight,
                            const torch::Tensor& bias);
// Rotary positions in one pass (rotate_pairs): fp32, or bf16 inference.
bool rotate_pairs_kernel(const torch::Tensor& x, const torch::Tensor& cos, const torch::Tensor& sin);
// Attention without a score tensor (blocked_attention): fp32 training or inference, bf16
// inference (`training`: the module's mode).
bool blocked_attention_kernel(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v, bool training);
// FiLM and a decoder block's residual sum in one pass (film_residual), inference.
bool film_residual_kernel(const torch::Tensor& x, const torch::Tensor& y, const torch::Tensor& time);

// Dance-Beat Navigator (dbn/):
// The temporal LSTM's inference kernel (lstm_kernel.h).
bool lstm_kernel(const torch::nn::LSTMOptions& options, bool training, const torch::Tensor& paths);
// The fused causal trajectory attention (causal_attention_kernel.h), fp32, with gradients.
bool causal_attention_kernel(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                             const torch::Tensor& lag_bias);
// A trajectory-attention layer's inference for every frame at once (forward_every_frame).
bool every_frame_attention(bool training);

// Both networks (model/common/rows.h): inference rows or samples split over the threads, each
// running its whole part.
bool split_over_threads(const torch::Device& device);
// model::Dropout's counter-based masks (numbered within a data-parallel global batch), on the
// CPU; libtorch's own dropout elsewhere. The reference path keeps them: they are the masks'
// definition, not a kernel.
bool counter_based_dropout(const torch::Tensor& x);

}  // namespace troupe::ops
