#pragma once
// Building blocks of the Multi-Dancer Transformer: rotary positions, multi-head attention,
// FiLM conditioning, the diffusion-time embedding and the pre-LN blocks built from them.
#include <torch/torch.h>

#include "model/common/dropout.h"

namespace troupe::tcdiff {

// Rotary position embedding (RoPE) tables for one sequence: cos/sin of position x frequency,
// each (L, head_dim), frequencies 10000^(-2i/head_dim) repeated for adjacent channel pairs.
struct Rotary {
  torch::Tensor cos, sin;
  static Rotary at_positions(const torch::Tensor& positions, int64_t head_dim);
  // Rotates (B, heads, L, head_dim) queries or keys.
  torch::Tensor apply(const torch::Tensor& x) const;
  // The same tables times `factor`: apply() then also scales, in the same pass (the attention
  // scales its queries so).
  Rotary scaled(double factor) const;
};

// One attention's projected keys (rotated) and values, (B, heads, Lk, d/h) each.
struct KeysValues {
  torch::Tensor k, v;
  KeysValues followed_by(const KeysValues& more) const;  // concatenated along Lk
  KeysValues rows(int64_t begin, int64_t count) const;     // samples begin..begin+count-1
};

// torch::nn::Linear (the same parameters) whose CPU inference runs on oneDNN with the bias in the
// product: float32 on its inner product instead of the BLAS, which is faster at the denoiser's
// commonest product, bf16 as one addmm of the rows instead of nn::Linear's product and separate
// bias pass (docs/tcdiff_kernels.md, "Linear layers on oneDNN"). With gradients, on other devices
// and dtypes, or without oneDNN in libtorch, it is nn::Linear.
class LinearOneDnnImpl : public torch::nn::LinearImpl {
 public:
  using torch::nn::LinearImpl::LinearImpl;
  torch::Tensor forward(const torch::Tensor& x);
};
TORCH_MODULE(LinearOneDnn);

// Multi-head attention with rotary positions on queries and keys (a true relative encoding:
// token t attends to token s by their frame distance).
class MultiHeadAttentionImpl : public torch::nn::Module {
 public:
  MultiHeadAttentionImpl(int64_t dim, int64_t heads, double dropout);
  // queries (B, Lq, d), keys_values (B, Lk, d), key_bias (B, Lk) added to every query's scores
  // (0 or -inf, to mask keys out) or undefined -> (B, Lq, d)
  torch::Tensor forward(const torch::Tensor& queries, const torch::Tensor& keys_values, const Rotary& rotary_q,
                        const Rotary& rotary_k, const torch::Tensor& key_bias = {});
  // The same in two halves, so that keys and values that do not change can be projected once:
  // keys_values (B, Lk, d) -> KeysValues; then the queries against them.
  KeysValues project_keys_values(const torch::Tensor& keys_values, const Rotary& rotary_k);
  torch::Tensor attend(const torch::Tensor& queries, const Rotary& rotary_q, const KeysValues& keys_values,
                       const torch::Tensor& key_bias = {});

 private:
  torch::Tensor split_heads(const torch::Tensor& x) const;  // (B, L, d) -> (B, h, L, d/h)
  int64_t heads_;
  LinearOneDnn to_q_{nullptr}, to_k_{nullptr}, to_v_{nullptr}, to_out_{nullptr};
  model::Dropout attention_dropout_{nullptr};
};
TORCH_MODULE(MultiHeadAttention);

// LayerNorm (the same parameters and results as torch::nn::LayerNorm) that normalizes inputs of
// other types in fp32 and returns their type: libtorch 1.13's bf16 LayerNorm on the CPU is far
// slower than its fp32 one (docs/tcdiff_kernels.md, "bf16 LayerNorm"). CPU bf16 inference runs
// each row in float in one pass (layer_norm_bf16), without float copies of the input and output.
class LayerNormFp32Impl : public torch::nn::LayerNormImpl {
 public:
  using torch::nn::LayerNormImpl::LayerNormImpl;
  torch::Tensor forward(const torch::Tensor& x);
};
TORCH_MODULE(LayerNormFp32);

// Mish, computed in fp32 and returned in x's type: libtorch 1.13 has no bf16 Mish on the CPU
// (diffusion/precision.h runs the model in bf16). It only sees the small (B, 4d) time features.
torch::Tensor mish_in_fp32(const torch::Tensor& x);

// Feature-wise linear modulation by the diffusion time: y -> (1 + gamma) * y + beta.
class FilmImpl : public torch::nn::Module {
 public:
  explicit FilmImpl(int64_t dim);
  // y (B, L, d), time (B, d)
  torch::Tensor forward(const torch::Tensor& y, const torch::Tensor& time);
  // x + forward(y, time), x (B, L, d): a decoder block's residual sum. CPU inference in fp32 or
  // bf16 does it in one pass (film_residual), otherwise it is the operations.
  torch::Tensor residual_add(const torch::Tensor& x, const torch::Tensor& y, const torch::Tensor& time);

 private:
  torch::nn::Linear to_scale_shift_{nullptr};
};
TORCH_MODULE(Film);

// Position-wise feed-forward: Linear, GELU, dropout, Linear.
class FeedForwardImpl : public torch::nn::Module {
 public:
  FeedForwardImpl(int64_t dim, int64_t hidden, double dropout);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::Sequential net_{nullptr};
};
TORCH_MODULE(FeedForward);

// Sinusoidal embedding of integer diffusion times t (B,) -> (B, dim), [sin | cos].
torch::Tensor sinusoidal_time_embedding(const torch::Tensor& t, int64_t dim);

// Pre-LN transformer encoder layer with rotary self-attention (the music encoder).
class EncoderLayerImpl : public torch::nn::Module {
 public:
  EncoderLayerImpl(int64_t dim, int64_t heads, int64_t ff_dim, double dropout);
  torch::Tensor forward(const torch::Tensor& x, const Rotary& rotary);

 private:
  LayerNormFp32 norm1_{nullptr}, norm2_{nullptr};
  MultiHeadAttention attention_{nullptr};
  FeedForward feed_forward_{nullptr};
  model::Dropout dropout_{nullptr};
};
TORCH_MODULE(EncoderLayer);

// The EDGE decoder block D(x, T, M) of Eq. 5: FiLM-modulated self-attention over all dancers'
// tokens, cross-attention to the music and time memory, and feed-forward, each pre-LN + residual.
// x (B, ...) -> (rows, ...): x repeated whole along the batch, rows / B times (x itself for B).
torch::Tensor repeat_batch(const torch::Tensor& x, int64_t rows);

class DecoderBlockImpl : public torch::nn::Module {
 public:
  DecoderBlockImpl(int64_t dim, int64_t heads, int64_t ff_dim, double dropout);
  // x (B, L, d), memory (B, M, d), time (B, d), self_key_bias (B, L) or undefined: the
  // self-attention's key mask (padding dancers' tokens). With memory_prefix, the
  // cross-attention's keys and values are memory_prefix's followed by memory's. -> (B, L, d)
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& memory, const torch::Tensor& time,
                        const Rotary& rotary_x, const Rotary& rotary_memory, const torch::Tensor& self_key_bias = {},
                        const KeysValues* memory_prefix = nullptr);
  // forward in its two parts, so that x shared by G groups of conditions (both classifier-free
  // guidance branches) runs the self-attention, which sees neither condition, once:
  // x (B, L, d) -> the self-attention's output (B, L, d), before FiLM;
  torch::Tensor self_attended(const torch::Tensor& x, const Rotary& rotary_x, const torch::Tensor& self_key_bias = {});
  // then x and that output repeated for every group (rows = G B, L, d), with memory and time of
  // the rows -> (rows, L, d).
  torch::Tensor conditioned(const torch::Tensor& x, const torch::Tensor& attended, const torch::Tensor& memory,
                            const torch::Tensor& time, const Rotary& rotary_x, const Rotary& rotary_memory,
                            const KeysValues* memory_prefix = nullptr);
  // The cross-attention's keys and values of memory rows (B, M, d) at rotary positions.
  KeysValues cross_keys_values(const torch::Tensor& memory, const Rotary& rotary_memory);

 private:
  LayerNormFp32 norm_self_{nullptr}, norm_cross_{nullptr}, norm_ff_{nullptr};
  MultiHeadAttention self_attention_{nullptr}, cross_attention_{nullptr};
  FeedForward feed_forward_{nullptr};
  Film film_self_{nullptr}, film_cross_{nullptr}, film_ff_{nullptr};
  model::Dropout dropout_{nullptr};
};
TORCH_MODULE(DecoderBlock);

}  // namespace troupe::tcdiff
