#include "model/tcdiff/layers.h"

#include <cmath>

#include "model/common/batch_shard.h"
#include "model/common/ops.h"
#include "model/tcdiff/cpu_kernels.h"

namespace troupe::tcdiff {
namespace nn = torch::nn;

Rotary Rotary::at_positions(const torch::Tensor& positions, int64_t head_dim) {
  const auto options = torch::TensorOptions().dtype(torch::kFloat32).device(positions.device());
  const auto inv_freq = torch::pow(10000.0, -torch::arange(0, head_dim, 2, options) / static_cast<double>(head_dim));
  const auto angles = positions.to(options).unsqueeze(1) * inv_freq.repeat_interleave(2).unsqueeze(0);  // (L, hd)
  return {angles.cos(), angles.sin()};
}

torch::Tensor Rotary::apply(const torch::Tensor& x) const {
  if (ops::rotate_pairs_kernel(x, cos, sin)) return rotate_pairs(x, cos, sin);
  // rotate_half pairs channels (2i, 2i+1) -> (-x_{2i+1}, x_{2i}).
  const auto pairs = x.unflatten(-1, {x.size(-1) / 2, 2});
  const auto rotated = torch::stack({-pairs.select(-1, 1), pairs.select(-1, 0)}, -1).flatten(-2);
  return x * cos.to(x.dtype()) + rotated * sin.to(x.dtype());
}

Rotary Rotary::scaled(double factor) const { return {cos * factor, sin * factor}; }

namespace {
// Softmax over the last dimension of a tensor nothing else holds (fresh attention scores).
// Without autograd it is computed in place: no second (B, h, Lq, Lk) tensor per attention.
torch::Tensor softmax_last_dim(torch::Tensor& scores) {
  if (torch::GradMode::is_enabled()) return torch::softmax(scores, -1);
  return at::softmax_out(scores, scores, -1);
}
}  // namespace

MultiHeadAttentionImpl::MultiHeadAttentionImpl(int64_t dim, int64_t heads, double dropout) : heads_(heads) {
  TORCH_CHECK(dim % heads == 0 && (dim / heads) % 2 == 0, "attention: dim must split into even-sized heads");
  to_q_ = register_module("to_q", LinearOneDnn(dim, dim));
  to_k_ = register_module("to_k", LinearOneDnn(dim, dim));
  to_v_ = register_module("to_v", LinearOneDnn(dim, dim));
  to_out_ = register_module("to_out", LinearOneDnn(dim, dim));
  attention_dropout_ = register_module("attention_dropout", model::Dropout(dropout));
}

torch::Tensor MultiHeadAttentionImpl::split_heads(const torch::Tensor& x) const {
  return x.unflatten(-1, {heads_, x.size(-1) / heads_}).transpose(1, 2);
}

KeysValues KeysValues::followed_by(const KeysValues& more) const {
  return {torch::cat({k, more.k}, 2), torch::cat({v, more.v}, 2)};
}

KeysValues KeysValues::rows(int64_t begin, int64_t count) const {
  return {k.narrow(0, begin, count), v.narrow(0, begin, count)};
}

torch::Tensor MultiHeadAttentionImpl::forward(const torch::Tensor& queries, const torch::Tensor& keys_values,
                                              const Rotary& rotary_q, const Rotary& rotary_k,
                                              const torch::Tensor& key_bias) {
  return attend(queries, rotary_q, project_keys_values(keys_values, rotary_k), key_bias);
}

KeysValues MultiHeadAttentionImpl::project_keys_values(const torch::Tensor& keys_values, const Rotary& rotary_k) {
  return {rotary_k.apply(split_heads(to_k_(keys_values))), split_heads(to_v_(keys_values))};
}

torch::Tensor MultiHeadAttentionImpl::attend(const torch::Tensor& queries, const Rotary& rotary_q,
                                             const KeysValues& keys_values, const torch::Tensor& key_bias) {
  // Scaling q, inside its rotation, touches Lq x d/h values, not the Lq x Lk scores; the same
  // numbers whenever the scale is a power of two (head dims 4, 16, 64, 256), otherwise equal up
  // to float rounding.
  const double scale = 1.0 / std::sqrt(static_cast<double>(queries.size(-1) / heads_));
  const auto q = rotary_q.scaled(scale).apply(split_heads(to_q_(queries)));
  const auto &k = keys_values.k, &v = keys_values.v;
  // On the CPU in float32 the scores are never materialised, in sampling or in training.
  if (ops::blocked_attention_kernel(q, k, v, is_training())) {
    const double dropout = is_training() ? attention_dropout_->probability() : 0.0;
    if (dropout == 0.0) return to_out_(blocked_attention(q, k, v, key_bias));
    // The weights' mask, (B, heads, Lq, Lk), numbered within the global batch.
    const int64_t first = model::shard_first_element(q.size(0), q.size(0) * q.size(1) * q.size(2) * k.size(2));
    return to_out_(blocked_attention(q, k, v, key_bias, dropout, model::draw_dropout_seed(), first));
  }
  auto scores = torch::matmul(q, k.transpose(-1, -2));  // (B, h, Lq, Lk)
  if (key_bias.defined()) {
    scores = scores + key_bias.to(scores.dtype()).view({key_bias.size(0), 1, 1, key_bias.size(1)});
  }
  const auto weights = attention_dropout_(softmax_last_dim(scores));
  const auto out = torch::matmul(weights, v).transpose(1, 2).flatten(-2);  // (B, Lq, d)
  return to_out_(out);
}

torch::Tensor LinearOneDnnImpl::forward(const torch::Tensor& x) {
  if (!ops::linear_on_onednn(x, weight, bias)) return torch::nn::LinearImpl::forward(x);
  auto sizes = x.sizes().vec();
  sizes.back() = weight.size(0);
  const auto rows = x.reshape({-1, x.size(-1)}).contiguous();
  if (x.scalar_type() == torch::kBFloat16) return torch::addmm(bias, rows, weight.t()).view(sizes);
  return torch::mkldnn_linear(rows.to_mkldnn(), weight, bias).to_dense().view(sizes);
}

torch::Tensor LayerNormFp32Impl::forward(const torch::Tensor& x) {
  if (x.scalar_type() == torch::kFloat32) return torch::nn::LayerNormImpl::forward(x);
  if (ops::layer_norm_bf16_kernel(x, static_cast<int64_t>(options.normalized_shape().size()), weight, bias)) {
    return layer_norm_bf16(x, weight, bias, options.eps());
  }
  const auto fp32 = [](const torch::Tensor& t) { return t.defined() ? t.to(torch::kFloat32) : t; };
  return torch::layer_norm(fp32(x), options.normalized_shape(), fp32(weight), fp32(bias), options.eps())
      .to(x.scalar_type());
}

torch::Tensor mish_in_fp32(const torch::Tensor& x) { return torch::mish(x.to(torch::kFloat32)).to(x.scalar_type()); }

FilmImpl::FilmImpl(int64_t dim) { to_scale_shift_ = register_module("to_scale_shift", nn::Linear(dim, 2 * dim)); }

torch::Tensor FilmImpl::forward(const torch::Tensor& y, const torch::Tensor& time) {
  const auto scale_shift = to_scale_shift_(mish_in_fp32(time)).unsqueeze(1).chunk(2, -1);
  return (1 + scale_shift[0]) * y + scale_shift[1];
}

torch::Tensor FilmImpl::residual_add(const torch::Tensor& x, const torch::Tensor& y, const torch::Tensor& time) {
  if (!ops::film_residual_kernel(x, y, time)) return x + forward(y, time);
  return film_residual(x, y, to_scale_shift_(mish_in_fp32(time)));
}

FeedForwardImpl::FeedForwardImpl(int64_t dim, int64_t hidden, double dropout) {
  net_ = register_module("net", nn::Sequential(LinearOneDnn(dim, hidden), nn::GELU(), model::Dropout(dropout),
                                               LinearOneDnn(hidden, dim)));
}

torch::Tensor FeedForwardImpl::forward(const torch::Tensor& x) { return net_->forward(x); }

torch::Tensor sinusoidal_time_embedding(const torch::Tensor& t, int64_t dim) {
  const int64_t half = dim / 2;
  const auto options = torch::TensorOptions().dtype(torch::kFloat32).device(t.device());
  const auto freqs = torch::exp(-std::log(10000.0) * torch::arange(half, options) / static_cast<double>(half - 1));
  const auto angles = t.to(options).unsqueeze(1) * freqs.unsqueeze(0);
  return torch::cat({angles.sin(), angles.cos()}, -1);
}

EncoderLayerImpl::EncoderLayerImpl(int64_t dim, int64_t heads, int64_t ff_dim, double dropout) {
  norm1_ = register_module("norm1", LayerNormFp32(nn::LayerNormOptions({dim})));
  norm2_ = register_module("norm2", LayerNormFp32(nn::LayerNormOptions({dim})));
  attention_ = register_module("attention", MultiHeadAttention(dim, heads, dropout));
  feed_forward_ = register_module("feed_forward", FeedForward(dim, ff_dim, dropout));
  dropout_ = register_module("dropout", model::Dropout(dropout));
}

torch::Tensor EncoderLayerImpl::forward(const torch::Tensor& x, const Rotary& rotary) {
  const auto normed = norm1_(x);
  auto h = x + dropout_(attention_(normed, normed, rotary, rotary));
  return h + dropout_(feed_forward_(norm2_(h)));
}

torch::Tensor repeat_batch(const torch::Tensor& x, int64_t rows) {
  if (x.size(0) == rows) return x;
  TORCH_CHECK(rows % x.size(0) == 0, "repeat_batch: ", rows, " rows are not whole copies of ", x.size(0));
  std::vector<int64_t> copies(static_cast<size_t>(x.dim()), 1);
  copies[0] = rows / x.size(0);
  return x.repeat(copies);
}

DecoderBlockImpl::DecoderBlockImpl(int64_t dim, int64_t heads, int64_t ff_dim, double dropout) {
  norm_self_ = register_module("norm_self", LayerNormFp32(nn::LayerNormOptions({dim})));
  norm_cross_ = register_module("norm_cross", LayerNormFp32(nn::LayerNormOptions({dim})));
  norm_ff_ = register_module("norm_ff", LayerNormFp32(nn::LayerNormOptions({dim})));
  self_attention_ = register_module("self_attention", MultiHeadAttention(dim, heads, dropout));
  cross_attention_ = register_module("cross_attention", MultiHeadAttention(dim, heads, dropout));
  feed_forward_ = register_module("feed_forward", FeedForward(dim, ff_dim, dropout));
  film_self_ = register_module("film_self", Film(dim));
  film_cross_ = register_module("film_cross", Film(dim));
  film_ff_ = register_module("film_ff", Film(dim));
  dropout_ = register_module("dropout", model::Dropout(dropout));
}

torch::Tensor DecoderBlockImpl::forward(const torch::Tensor& x, const torch::Tensor& memory, const torch::Tensor& time,
                                        const Rotary& rotary_x, const Rotary& rotary_memory,
                                        const torch::Tensor& self_key_bias, const KeysValues* memory_prefix) {
  return conditioned(x, self_attended(x, rotary_x, self_key_bias), memory, time, rotary_x, rotary_memory,
                     memory_prefix);
}

torch::Tensor DecoderBlockImpl::self_attended(const torch::Tensor& x, const Rotary& rotary_x,
                                              const torch::Tensor& self_key_bias) {
  const auto normed = norm_self_(x);
  return self_attention_(normed, normed, rotary_x, rotary_x, self_key_bias);
}

torch::Tensor DecoderBlockImpl::conditioned(const torch::Tensor& x, const torch::Tensor& attended,
                                            const torch::Tensor& memory, const torch::Tensor& time,
                                            const Rotary& rotary_x, const Rotary& rotary_memory,
                                            const KeysValues* memory_prefix) {
  auto h = film_self_->residual_add(x, dropout_(attended), time);
  auto memory_keys_values = cross_keys_values(memory, rotary_memory);
  if (memory_prefix != nullptr) memory_keys_values = memory_prefix->followed_by(memory_keys_values);
  h = film_cross_->residual_add(h, dropout_(cross_attention_->attend(norm_cross_(h), rotary_x, memory_keys_values)),
                                time);
  return film_ff_->residual_add(h, dropout_(feed_forward_(norm_ff_(h))), time);
}

KeysValues DecoderBlockImpl::cross_keys_values(const torch::Tensor& memory, const Rotary& rotary_memory) {
  return cross_attention_->project_keys_values(memory, rotary_memory);
}

}  // namespace troupe::tcdiff
