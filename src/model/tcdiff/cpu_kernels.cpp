#include "model/tcdiff/cpu_kernels.h"

#include <ATen/Parallel.h>

#include <algorithm>
#include <vector>

#include "model/common/dropout_mask.h"
#include "model/common/vector_math.h"

namespace troupe::tcdiff {
namespace {

using namespace model::vector_math;

// Queries per task, forward and backward: all 750 of a (sample, head) at the paper size. In the
// backward pass dK and dV are then one product each instead of a sum over blocks, which made the
// paper-size training step faster than blocks of 256; in the forward pass whole (sample, head)s
// were also faster than every smaller block size measured (docs/tcdiff_kernels.md, "Attention by
// blocks"). The buffers are up to 3 x 2.25 MB per thread.
constexpr int64_t kQueryBlock = 1024;

// Each row of s (rows x n, leading dimension n) -> e^(row + bias - max), in place: the softmax
// weights times the row's sum of them, which goes into `sums`; the row's log-sum-exp goes into
// log_sum_exp; bias (n) or null. The caller divides the row's product with v by its sum, d values
// instead of n weights.
TROUPE_VECTOR_CLONES
void exponentiate_rows(float* s, int64_t rows, int64_t n, const float* bias, float* sums, float* log_sum_exp) {
  for (int64_t r = 0; r < rows; ++r) {
    float* x = s + r * n;
    if (bias != nullptr) {
      for (int64_t j = 0; j < n; ++j) x[j] += bias[j];
    }
    const float max = max_of(x, n);
    sums[r] = exponentiate_and_sum(x, n, max);
    log_sum_exp[r] = max + std::log(sums[r]);
  }
}

// Row r of the (rows, dim) matrix at x (row stride `stride`) divided by sums[r].
TROUPE_VECTOR_CLONES
void divide_rows(float* x, int64_t rows, int64_t dim, int64_t stride, const float* sums) {
  for (int64_t r = 0; r < rows; ++r) {
    const float scale = 1.0f / sums[r];
    for (int64_t c = 0; c < dim; ++c) x[r * stride + c] *= scale;
  }
}

// The same weights again from the scores s and the saved log-sum-exps: exp(s + bias - lse), in place.
TROUPE_VECTOR_CLONES
void weights_from_log_sum_exp(float* s, int64_t rows, int64_t n, const float* bias, const float* log_sum_exp) {
  for (int64_t r = 0; r < rows; ++r) {
    float* x = s + r * n;
    if (bias != nullptr) {
      for (int64_t j = 0; j < n; ++j) x[j] += bias[j];
    }
    for (int64_t j = 0; j < n; ++j) x[j] = exp_nonpositive(std::min(x[j] - log_sum_exp[r], 0.0f));
  }
}

// out[i] = x[i] * mask of element first + i, for i < count (out may be x). The mask is passed by
// value so that the loop vectorises (see model/common/dropout.cpp).
TROUPE_VECTOR_CLONES
void multiply_by_mask(const model::MaskParameters mask, int64_t first, int64_t count, const float* x, float* out) {
  for (int64_t i = 0; i < count; ++i) out[i] = x[i] * mask.at(first + i);
}

// The softmax's gradient in place: dp <- w (dp - D_r) for each row r, with D_r = sum_j w_rj dp_rj
// given (it equals dO_r . O_r).
TROUPE_VECTOR_CLONES
void softmax_gradient_rows(const float* w, float* dp, int64_t rows, int64_t n, const float* d) {
  for (int64_t r = 0; r < rows; ++r) {
    for (int64_t j = 0; j < n; ++j) dp[r * n + j] = w[r * n + j] * (dp[r * n + j] - d[r]);
  }
}

// One row of x cos + rotate_half(x) sin: (x_2i, x_2i+1) -> (x_2i c - x_2i+1 s, x_2i+1 c + x_2i s),
// in float whatever x's type (float or bf16), rounded once to it.
template <typename T>
TROUPE_INLINE void rotate_row_of(const T* x, const float* c, const float* s, int64_t dim, T* out) {
  for (int64_t j = 0; j < dim; j += 2) {
    const float even = static_cast<float>(x[j]), odd = static_cast<float>(x[j + 1]);
    out[j] = static_cast<T>(even * c[j] - odd * s[j]);
    out[j + 1] = static_cast<T>(odd * c[j + 1] + even * s[j + 1]);
  }
}

TROUPE_VECTOR_CLONES
void rotate_row(const float* x, const float* c, const float* s, int64_t dim, float* out) {
  rotate_row_of(x, c, s, dim, out);
}

TROUPE_VECTOR_CLONES
void rotate_row(const c10::BFloat16* x, const float* c, const float* s, int64_t dim, c10::BFloat16* out) {
  rotate_row_of(x, c, s, dim, out);
}

// R rows of the bf16 scores s (leading dimension n) -> their softmax weights, in place: the
// exponentials, their sum and the division in float (rows: R x n floats of scratch), each weight
// rounded once. bias (n) or null.
template <int R>
TROUPE_INLINE void softmax_of_rows_bf16(c10::BFloat16* s, int64_t n, const float* bias, float* rows) {
  float* row[R];
  for (int r = 0; r < R; ++r) {
    row[r] = rows + r * n;
    const c10::BFloat16* x = s + r * n;
    for (int64_t j = 0; j < n; ++j) row[r][j] = static_cast<float>(x[j]);
    if (bias != nullptr) {
      for (int64_t j = 0; j < n; ++j) row[r][j] += bias[j];
    }
  }
  float max[R], sum[R];
  for (int r = 0; r < R; ++r) max[r] = max_of(row[r], n);
  exponentiate_and_sum_rows<R>(row, n, max, sum);
  for (int r = 0; r < R; ++r) {
    const float scale = 1.0f / sum[r];
    c10::BFloat16* x = s + r * n;
    for (int64_t j = 0; j < n; ++j) x[j] = static_cast<c10::BFloat16>(row[r][j] * scale);
  }
}

// Each row of the bf16 scores s (rows x n) -> its softmax weights, in place, two rows at a time
// (vector_math.h: their reductions overlap). scratch: 2 n floats.
TROUPE_VECTOR_CLONES
void softmax_rows_bf16(c10::BFloat16* s, int64_t rows, int64_t n, const float* bias, float* scratch) {
  int64_t r = 0;
  for (; r + 2 <= rows; r += 2) softmax_of_rows_bf16<2>(s + r * n, n, bias, scratch);
  if (r < rows) softmax_of_rows_bf16<1>(s + r * n, n, bias, scratch);
}

// One row of LayerNorm: y = (x - mean) / sqrt(variance + eps) * w + b in float (row: n floats
// of scratch), each output rounded once to bf16.
TROUPE_VECTOR_CLONES
void normalize_row_bf16(const c10::BFloat16* x, int64_t n, const float* w, const float* b, float eps, float* row,
                        c10::BFloat16* y) {
  for (int64_t j = 0; j < n; ++j) row[j] = static_cast<float>(x[j]);
  const float mean = sum_of(row, n) / static_cast<float>(n);
  for (int64_t j = 0; j < n; ++j) row[j] -= mean;
  const float inverse_std = 1.0f / std::sqrt(dot(row, row, n) / static_cast<float>(n) + eps);
  for (int64_t j = 0; j < n; ++j) y[j] = static_cast<c10::BFloat16>(row[j] * inverse_std * w[j] + b[j]);
}

// One row of x + (1 + scale) * y + shift, in float whatever the type (float or bf16), rounded once.
template <typename T>
TROUPE_INLINE void film_row_of(const T* x, const T* y, const float* scale, const float* shift, int64_t dim, T* out) {
  for (int64_t j = 0; j < dim; ++j) {
    out[j] = static_cast<T>(static_cast<float>(x[j]) + (1.0f + scale[j]) * static_cast<float>(y[j]) + shift[j]);
  }
}

TROUPE_VECTOR_CLONES
void film_row(const float* x, const float* y, const float* scale, const float* shift, int64_t dim, float* out) {
  film_row_of(x, y, scale, shift, dim, out);
}

TROUPE_VECTOR_CLONES
void film_row(const c10::BFloat16* x, const c10::BFloat16* y, const float* scale, const float* shift, int64_t dim,
              c10::BFloat16* out) {
  film_row_of(x, y, scale, shift, dim, out);
}

template <typename T>
torch::Tensor film_residual_of(const torch::Tensor& x, const torch::Tensor& y, const torch::Tensor& scale_shift) {
  const int64_t length = x.size(1), dim = x.size(2);
  const auto x_rows = x.contiguous(), y_rows = y.contiguous();
  const auto modulation = scale_shift.to(torch::kFloat).contiguous();
  auto out = torch::empty_like(x_rows);
  const T *x_data = x_rows.data_ptr<T>(), *y_data = y_rows.data_ptr<T>();
  const float* modulation_data = modulation.data_ptr<float>();
  T* out_data = out.data_ptr<T>();
  at::parallel_for(0, x.size(0) * length, 64, [&](int64_t begin, int64_t end) {
    for (int64_t row = begin; row < end; ++row) {
      const float* scale = modulation_data + row / length * 2 * dim;
      film_row(x_data + row * dim, y_data + row * dim, scale, scale + dim, dim, out_data + row * dim);
    }
  });
  return out;
}

// The (rows, cols) matrix at t's element (b, h, first, 0), with t's strides. Made without the
// dispatcher's select and narrow, whose overhead showed in a guided paper-size forward
// (docs/tcdiff_kernels.md, "Attention by blocks").
torch::Tensor matrix_at(const torch::Tensor& t, int64_t b, int64_t h, int64_t first, int64_t rows, int64_t cols) {
  const auto offset = b * t.stride(0) + h * t.stride(1) + first * t.stride(2);
  return torch::from_blob(static_cast<char*>(t.data_ptr()) + offset * t.element_size(), {rows, cols},
                          {t.stride(2), t.stride(3)}, t.options());
}

// x (B, heads, L, d) of type T with unit channel stride -> x * cos + rotate_half(x) * sin, contiguous.
template <typename T>
torch::Tensor rotate_each_pair_of(const torch::Tensor& x, const torch::Tensor& cos, const torch::Tensor& sin) {
  const int64_t heads = x.size(1), length = x.size(2), dim = x.size(3);
  auto out = torch::empty(x.sizes(), x.options());
  const T* x_data = x.data_ptr<T>();
  const float *cos_data = cos.data_ptr<float>(), *sin_data = sin.data_ptr<float>();
  T* out_data = out.data_ptr<T>();
  at::parallel_for(0, x.size(0) * heads * length, 256, [&](int64_t begin, int64_t end) {
    for (int64_t row = begin; row < end; ++row) {
      const int64_t b = row / (heads * length), h = row / length % heads, l = row % length;
      rotate_row(x_data + b * x.stride(0) + h * x.stride(1) + l * x.stride(2), cos_data + l * dim,
                 sin_data + l * dim, dim, out_data + row * dim);
    }
  });
  return out;
}

torch::Tensor rotate_each_pair(const torch::Tensor& x, const torch::Tensor& cos, const torch::Tensor& sin) {
  if (x.scalar_type() == torch::kBFloat16) return rotate_each_pair_of<c10::BFloat16>(x, cos, sin);
  return rotate_each_pair_of<float>(x, cos, sin);
}

// Each pair (x_2i, x_2i+1) turns by its angle; the gradient turns back by the same angle,
// i.e. rotates with -sin.
class RotatePairs : public torch::autograd::Function<RotatePairs> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x,
                               const torch::Tensor& cos, const torch::Tensor& sin) {
    ctx->save_for_backward({cos, sin});
    return rotate_each_pair(x.stride(3) == 1 ? x : x.contiguous(), cos, sin);
  }
  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx,
                                               torch::autograd::tensor_list grad_outputs) {
    const auto saved = ctx->get_saved_variables();
    return {rotate_each_pair(grad_outputs[0].contiguous(), saved[0], -saved[1]), torch::Tensor(), torch::Tensor()};
  }
};

// Sample b's key bias (Lk), or null for none (an empty bias tensor).
const float* bias_of(const torch::Tensor& bias, int64_t b, int64_t keys) {
  return bias.numel() == 0 ? nullptr : bias.data_ptr<float>() + b * keys;
}

// Attention by blocks of queries (cpu_kernels.h). The forward pass keeps each row's log-sum-exp;
// the backward pass, one (sample, head) per task so that dk and dv accumulate on one thread,
// recomputes each block's weights from them and regenerates its dropout mask.
class BlockedAttention : public torch::autograd::Function<BlockedAttention> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& q, const torch::Tensor& k,
                               const torch::Tensor& v, const torch::Tensor& bias, double dropout, int64_t seed,
                               int64_t first_element) {
    const int64_t batch = q.size(0), heads = q.size(1), queries = q.size(2), keys = k.size(2), dim = q.size(3);
    auto out = torch::empty({batch, queries, heads, dim}, q.options());
    auto log_sum_exp = torch::empty({batch, heads, queries}, q.options());
    const auto out_heads = out.transpose(1, 2);  // (B, heads, Lq, d) over out's memory
    const model::MaskParameters mask(dropout, static_cast<uint32_t>(seed), first_element);
    const int64_t blocks = (queries + kQueryBlock - 1) / kQueryBlock;
    at::parallel_for(0, batch * heads * blocks, 1, [&](int64_t begin, int64_t end) {
      std::vector<float> buffer(static_cast<size_t>(std::min(kQueryBlock, queries) * keys));
      std::vector<float> sums(static_cast<size_t>(kQueryBlock));
      for (int64_t task = begin; task < end; ++task) {
        const int64_t b = task / (heads * blocks), h = task / blocks % heads, first = task % blocks * kQueryBlock;
        const int64_t rows = std::min(kQueryBlock, queries - first);
        const int64_t row0 = (b * heads + h) * queries + first;  // the block's first row of all (B, heads, Lq)
        auto weights = torch::from_blob(buffer.data(), {rows, keys}, q.options());
        // The products run on this task's thread: BLAS does not start threads of its own inside
        // a parallel region.
        at::mm_out(weights, matrix_at(q, b, h, first, rows, dim), matrix_at(k, b, h, 0, keys, dim).t());
        exponentiate_rows(buffer.data(), rows, keys, bias_of(bias, b, keys), sums.data(),
                          log_sum_exp.data_ptr<float>() + row0);
        if (dropout > 0.0) multiply_by_mask(mask, row0 * keys, rows * keys, buffer.data(), buffer.data());
        auto rows_out = matrix_at(out_heads, b, h, first, rows, dim);
        at::mm_out(rows_out, weights, matrix_at(v, b, h, 0, keys, dim));
        divide_rows(rows_out.data_ptr<float>(), rows, dim, rows_out.stride(0), sums.data());
      }
    });
    ctx->save_for_backward({q, k, v, bias, out, log_sum_exp});
    ctx->saved_data["dropout"] = dropout;
    ctx->saved_data["seed"] = seed;
    ctx->saved_data["first"] = first_element;
    return out.flatten(2);
  }

  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx,
                                               torch::autograd::tensor_list grad_outputs) {
    const auto saved = ctx->get_saved_variables();
    const auto &q = saved[0], &k = saved[1], &v = saved[2], &bias = saved[3], &out = saved[4],
               &log_sum_exp = saved[5];
    const double dropout = ctx->saved_data["dropout"].toDouble();
    const model::MaskParameters mask(dropout, static_cast<uint32_t>(ctx->saved_data["seed"].toInt()),
                                     ctx->saved_data["first"].toInt());
    const int64_t batch = q.size(0), heads = q.size(1), queries = q.size(2), keys = k.size(2), dim = q.size(3);
    const auto heads_of = [&](const torch::Tensor& rows) { return rows.view({batch, -1, heads, dim}).transpose(1, 2); };
    const auto d_out = heads_of(grad_outputs[0].contiguous()), out_heads = heads_of(out);
    auto dq = torch::empty({batch, queries, heads, dim}, q.options());
    auto dk = torch::zeros({batch, keys, heads, dim}, q.options()), dv = torch::zeros_like(dk);
    const auto dq_heads = dq.transpose(1, 2), dk_heads = dk.transpose(1, 2), dv_heads = dv.transpose(1, 2);
    at::parallel_for(0, batch * heads, 1, [&](int64_t begin, int64_t end) {
      const auto block_size = static_cast<size_t>(std::min(kQueryBlock, queries) * keys);
      std::vector<float> w_buffer(block_size), dp_buffer(block_size), kept_buffer(dropout > 0.0 ? block_size : 0);
      std::vector<float> d_rows(static_cast<size_t>(kQueryBlock));
      for (int64_t task = begin; task < end; ++task) {
        const int64_t b = task / heads, h = task % heads;
        const auto k_bh = matrix_at(k, b, h, 0, keys, dim), v_bh = matrix_at(v, b, h, 0, keys, dim);
        auto dk_bh = matrix_at(dk_heads, b, h, 0, keys, dim), dv_bh = matrix_at(dv_heads, b, h, 0, keys, dim);
        for (int64_t first = 0; first < queries; first += kQueryBlock) {
          const int64_t rows = std::min(kQueryBlock, queries - first), row0 = task * queries + first;
          const auto q_rows = matrix_at(q, b, h, first, rows, dim), d_out_rows = matrix_at(d_out, b, h, first, rows, dim);
          auto w = torch::from_blob(w_buffer.data(), {rows, keys}, q.options());
          auto dp = torch::from_blob(dp_buffer.data(), {rows, keys}, q.options());
          at::mm_out(w, q_rows, k_bh.t());
          weights_from_log_sum_exp(w_buffer.data(), rows, keys, bias_of(bias, b, keys),
                                   log_sum_exp.data_ptr<float>() + row0);
          auto kept = w;  // the weights after dropout, which multiplied v
          if (dropout > 0.0) {
            multiply_by_mask(mask, row0 * keys, rows * keys, w_buffer.data(), kept_buffer.data());
            kept = torch::from_blob(kept_buffer.data(), {rows, keys}, q.options());
          }
          dv_bh.addmm_(kept.t(), d_out_rows);
          at::mm_out(dp, d_out_rows, v_bh.t());
          if (dropout > 0.0) multiply_by_mask(mask, row0 * keys, rows * keys, dp_buffer.data(), dp_buffer.data());
          const auto out_rows = matrix_at(out_heads, b, h, first, rows, dim);
          for (int64_t r = 0; r < rows; ++r) {
            d_rows[static_cast<size_t>(r)] = dot(d_out_rows.data_ptr<float>() + r * d_out_rows.stride(0),
                                                 out_rows.data_ptr<float>() + r * out_rows.stride(0), dim);
          }
          softmax_gradient_rows(w_buffer.data(), dp_buffer.data(), rows, keys, d_rows.data());  // dp is now ds
          auto dq_rows = matrix_at(dq_heads, b, h, first, rows, dim);
          at::mm_out(dq_rows, dp, k_bh);
          dk_bh.addmm_(dp.t(), q_rows);
        }
      }
    });
    return {dq_heads, dk_heads, dv_heads, torch::Tensor(), torch::Tensor(), torch::Tensor(), torch::Tensor()};
  }
};

// bf16 attention without gradients: the same blocks, with oneDNN's bf16 products (faster than
// fp32's on AVX-512 BF16) and the softmax in float; the weights, rounded to bf16, are
// normalised before the product with v.
torch::Tensor blocked_attention_bf16_inference(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                                               const torch::Tensor& bias) {
  const int64_t batch = q.size(0), heads = q.size(1), queries = q.size(2), keys = k.size(2), dim = q.size(3);
  auto out = torch::empty({batch, queries, heads, dim}, q.options());
  const auto out_heads = out.transpose(1, 2);
  const int64_t blocks = (queries + kQueryBlock - 1) / kQueryBlock;
  // oneDNN's bf16 product weights x v runs slower when v's rows are a head's slice of
  // (Lk, heads x d) rows, as split heads are: one copy to rows of d per head costs less than it
  // saves. fp32 products show no such difference (docs/tcdiff_kernels.md, "Attention by blocks").
  const auto v_heads = v.contiguous();
  at::parallel_for(0, batch * heads * blocks, 1, [&](int64_t begin, int64_t end) {
    auto buffer = torch::empty({std::min(kQueryBlock, queries) * keys}, q.options());
    std::vector<float> scratch(static_cast<size_t>(2 * keys));
    for (int64_t task = begin; task < end; ++task) {
      const int64_t b = task / (heads * blocks), h = task / blocks % heads, first = task % blocks * kQueryBlock;
      const int64_t rows = std::min(kQueryBlock, queries - first);
      auto weights = buffer.narrow(0, 0, rows * keys).view({rows, keys});
      at::mm_out(weights, matrix_at(q, b, h, first, rows, dim), matrix_at(k, b, h, 0, keys, dim).t());
      softmax_rows_bf16(weights.data_ptr<c10::BFloat16>(), rows, keys, bias_of(bias, b, keys), scratch.data());
      auto rows_out = matrix_at(out_heads, b, h, first, rows, dim);
      at::mm_out(rows_out, weights, matrix_at(v_heads, b, h, 0, keys, dim));
    }
  });
  return out.flatten(2);
}

}  // namespace

torch::Tensor blocked_attention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                                const torch::Tensor& key_bias, double dropout, uint32_t seed, int64_t first_element) {
  // libtorch 1.13's custom functions take no undefined tensors: no bias is an empty one.
  const auto bias = key_bias.defined() ? key_bias.to(torch::kFloat).contiguous()
                                       : torch::empty({0}, q.options().dtype(torch::kFloat));
  if (q.scalar_type() == torch::kBFloat16) {
    TORCH_CHECK(!torch::GradMode::is_enabled() && dropout == 0.0, "blocked_attention: bf16 is for inference only");
    return blocked_attention_bf16_inference(q, k, v, bias);
  }
  return BlockedAttention::apply(q, k, v, bias, dropout, static_cast<int64_t>(seed), first_element);
}

torch::Tensor layer_norm_bf16(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias,
                              double eps) {
  const int64_t n = x.size(-1);
  const auto rows = x.contiguous();
  auto out = torch::empty_like(rows);
  const auto w = weight.to(torch::kFloat).contiguous(), b = bias.to(torch::kFloat).contiguous();
  const auto* x_data = rows.data_ptr<c10::BFloat16>();
  auto* out_data = out.data_ptr<c10::BFloat16>();
  at::parallel_for(0, rows.numel() / n, 64, [&](int64_t begin, int64_t end) {
    std::vector<float> row(static_cast<size_t>(n));
    for (int64_t r = begin; r < end; ++r) {
      normalize_row_bf16(x_data + r * n, n, w.data_ptr<float>(), b.data_ptr<float>(), static_cast<float>(eps),
                         row.data(), out_data + r * n);
    }
  });
  return out;
}

torch::Tensor film_residual(const torch::Tensor& x, const torch::Tensor& y, const torch::Tensor& scale_shift) {
  TORCH_CHECK(!torch::GradMode::is_enabled() && x.dim() == 3 && y.sizes() == x.sizes() &&
                  y.scalar_type() == x.scalar_type() && scale_shift.sizes() == torch::IntArrayRef({x.size(0), 2 * x.size(2)}),
              "film_residual: expected x, y (B, L, d) of one type and scale_shift (B, 2d) without gradients, got ",
              x.sizes(), ", ", y.sizes(), " and ", scale_shift.sizes());
  if (x.scalar_type() == torch::kBFloat16) return film_residual_of<c10::BFloat16>(x, y, scale_shift);
  return film_residual_of<float>(x, y, scale_shift);
}

torch::Tensor rotate_pairs(const torch::Tensor& x, const torch::Tensor& cos, const torch::Tensor& sin) {
  return RotatePairs::apply(x, cos.contiguous(), sin.contiguous());
}

}  // namespace troupe::tcdiff
