#pragma once
// CPU fast paths of the denoiser's layers (layers.h) for float32 tensors, and for bfloat16 ones in
// inference (diffusion/precision.h). Each computes what the layer's libtorch operations compute,
// in fewer passes over memory (bf16: in float, rounded once); other devices and dtypes keep the
// operations.
#include <torch/torch.h>

namespace troupe::tcdiff {

// When each applies: model/common/ops.h.

// Attention, one block of queries at a time:
//
//   out = dropout(softmax(q k^T + key_bias)) v   per (sample, head)
//
// The plain version materialises (B, heads, Lq, Lk) scores: at the paper size (C = 5 dancers x
// 150 frames = 750 tokens, 8 heads, both guidance branches) that is 36 MB per self-attention,
// written and read three times from main memory, and training keeps them (and the weights)
// for the backward pass. Here each task scores a block of queries into a buffer of its own,
// exponentiates it in place with a vectorised exp, multiplies by v and divides each row of the
// product by its sum of weights, so no score tensor is ever allocated. Only each row's log-sum-exp is kept: the backward pass
// recomputes a block's weights from it, as flash attention does.
// Dropout (probability `dropout`, 0 for none) is model::Dropout's counter-based mask of the
// (B, heads, Lq, Lk) weights with `seed`, the mask apply_dropout(weights, dropout, seed,
// first_element) uses, regenerated block by block.
// q (B, heads, Lq, d) already scaled, k and v (B, heads, Lk, d), key_bias (B, Lk) added to every
// query's scores (0 or -inf) or undefined -> (B, Lq, heads * d), the heads side by side.
// Differentiable in q, k and v when they are float32. bfloat16 tensors are for inference (no
// gradients, no dropout): the products run in bf16 on oneDNN, each row's softmax in float, and the
// weights are rounded to bf16 once, already normalised.
torch::Tensor blocked_attention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                                const torch::Tensor& key_bias, double dropout = 0.0, uint32_t seed = 0,
                                int64_t first_element = 0);

// LayerNorm over the last dimension of a bf16 x, with weight and bias (that dimension's size, any
// floating type): each row is normalised in float and rounded once, in one pass, without the float
// copies of x. No gradients.
torch::Tensor layer_norm_bf16(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias,
                              double eps);

// x + (1 + scale) * y + shift in one pass, x and y (B, L, d) both float32 or both bf16,
// scale_shift (B, 2 d) [scale | shift] of any floating type: FiLM and the residual sum of a
// decoder block (FilmImpl::residual_add), computed in float and rounded once. No gradients.
torch::Tensor film_residual(const torch::Tensor& x, const torch::Tensor& y, const torch::Tensor& scale_shift);

// Rotary positions in one pass: x (B, heads, L, d) float32 or bfloat16, cos and sin (L, d)
// float32 -> x * cos + rotate_half(x) * sin in x's type, contiguous, where rotate_half pairs
// channels (2i, 2i+1) -> (-x_{2i+1}, x_{2i}) (Rotary::apply); bf16 is computed in float and
// rounded once. Differentiable in x: the gradient is the inverse rotation of the output
// gradient, again one pass.
torch::Tensor rotate_pairs(const torch::Tensor& x, const torch::Tensor& cos, const torch::Tensor& sin);

}  // namespace troupe::tcdiff
