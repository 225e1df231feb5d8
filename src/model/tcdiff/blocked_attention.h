#pragma once
// Inference attention for the denoiser on the CPU, one block of queries at a time.
//
//   out = softmax(q k^T + key_bias) v   per (sample, head)
//
// The plain version materialises (B, heads, Lq, Lk) scores: at the paper size (C = 5 dancers x
// 150 frames = 750 tokens, 8 heads, both guidance branches) that is 36 MB per self-attention,
// written and read three times from main memory. Here each task scores a block of queries into
// a buffer that stays in the core's cache, applies the softmax in place with a vectorised exp,
// and multiplies by v, so no score tensor is ever allocated. No autograd: sampling only.
#include <torch/torch.h>

namespace troupe::tcdiff {

// Whether blocked_attention computes this call: CPU float32 tensors, gradients off.
bool blocked_attention_applies(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v);

// q (B, heads, Lq, d) already scaled, k and v (B, heads, Lk, d), key_bias (B, Lk) added to every
// query's scores (0 or -inf) or undefined -> (B, Lq, heads * d), the heads side by side.
torch::Tensor blocked_attention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                                const torch::Tensor& key_bias);

}  // namespace troupe::tcdiff
