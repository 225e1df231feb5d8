#pragma once
// The attention of Eq. 3 over (dancer, frame) tokens: every query sees every real dancer's
// frames up to its own frame, with the learned per-head bias B at the frame lag.
//
//   out_i = sum_j softmax_j(q_i . k_j + B[h, t_i - t_j]) v_j   over keys j with t_j <= t_i
//
// Two implementations of the same function:
//   * a fused CPU kernel (float32) that visits only the allowed keys, never stores the score
//     matrix and recomputes it in the backward pass. The paper's 8 heads of width 8 over
//     C*W = 500 tokens make the scores, not the products, the cost of this model, and the kernel
//     also skips the masked half of them;
//   * the same computation from libtorch operations, for every other device and dtype (CUDA,
//     bf16), and as the independent truth the kernel's tests compare against.
#include <torch/torch.h>

namespace troupe::dbn {

// k, v: (B, heads, C*T, d), tokens dancer-major (token c*T + t).
// q: (B, heads, C*Tq, d), already scaled by 1/sqrt(d): the queries of the last Tq <= T frames of
// every dancer (token c*Tq + t is dancer c at frame T - Tq + t); Tq = T for all of them.
// lag_bias: (heads, W >= T), entry [h, l] is added at lag l = query frame - key frame.
// present: (B, C) bool, false for padding dancers, which are never keys; undefined = all real.
// Returns (B, heads, C*Tq, d). Differentiable in q, k, v and lag_bias.
torch::Tensor causal_trajectory_attention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                                          const torch::Tensor& lag_bias, const torch::Tensor& present, int64_t frames);

// The same through libtorch operations, any device and dtype.
torch::Tensor causal_trajectory_attention_reference(const torch::Tensor& q, const torch::Tensor& k,
                                                    const torch::Tensor& v, const torch::Tensor& lag_bias,
                                                    const torch::Tensor& present, int64_t frames);

}  // namespace troupe::dbn
