#include "model/tcdiff/cpu_kernels.h"

#include <ATen/Parallel.h>

#include <algorithm>
#include <vector>

#include "model/common/vector_math.h"

namespace troupe::tcdiff {
namespace {

using namespace model::vector_math;

// Queries per task. Of 32, 64, 128 and 256 rows, 256 was the fastest for a paper-size guided
// self-attention, (2, 8, 750, 64): 14.7-15.9 ms against 19.5-22.4 ms for the libtorch version on
// 2 threads (768 KB of scores per task); it still splits into 48 tasks for the threads.
constexpr int64_t kQueryBlock = 256;

// Each row of s (rows x n, leading dimension n) -> softmax(row + bias), in place; bias (n) or null.
TROUPE_VECTOR_CLONES
void softmax_rows(float* s, int64_t rows, int64_t n, const float* bias) {
  for (int64_t r = 0; r < rows; ++r) {
    float* x = s + r * n;
    if (bias != nullptr) {
      for (int64_t j = 0; j < n; ++j) x[j] += bias[j];
    }
    const float max = max_of(x, n);
    for (int64_t j = 0; j < n; ++j) x[j] = exp_nonpositive(x[j] - max);
    const float scale = 1.0f / sum_of(x, n);
    for (int64_t j = 0; j < n; ++j) x[j] *= scale;
  }
}

// One row of x cos + rotate_half(x) sin: (x_2i, x_2i+1) -> (x_2i c - x_2i+1 s, x_2i+1 c + x_2i s).
TROUPE_VECTOR_CLONES
void rotate_row(const float* x, const float* c, const float* s, int64_t dim, float* out) {
  for (int64_t j = 0; j < dim; j += 2) {
    out[j] = x[j] * c[j] - x[j + 1] * s[j];
    out[j + 1] = x[j + 1] * c[j + 1] + x[j] * s[j + 1];
  }
}

// The (rows, cols) matrix at t's element (b, h, first, 0), with t's strides. Made without the
// dispatcher's select and narrow, which took ~6 ms of a guided paper-size forward (~400 ms).
torch::Tensor matrix_at(const torch::Tensor& t, int64_t b, int64_t h, int64_t first, int64_t rows, int64_t cols) {
  const auto offset = b * t.stride(0) + h * t.stride(1) + first * t.stride(2);
  return torch::from_blob(t.data_ptr<float>() + offset, {rows, cols}, {t.stride(2), t.stride(3)}, t.options());
}

// x (B, heads, L, d) with unit channel stride -> x * cos + rotate_half(x) * sin, contiguous.
torch::Tensor rotate_each_pair(const torch::Tensor& x, const torch::Tensor& cos, const torch::Tensor& sin) {
  const int64_t heads = x.size(1), length = x.size(2), dim = x.size(3);
  auto out = torch::empty(x.sizes(), x.options());
  const float *x_data = x.data_ptr<float>(), *cos_data = cos.data_ptr<float>(), *sin_data = sin.data_ptr<float>();
  float* out_data = out.data_ptr<float>();
  at::parallel_for(0, x.size(0) * heads * length, 256, [&](int64_t begin, int64_t end) {
    for (int64_t row = begin; row < end; ++row) {
      const int64_t b = row / (heads * length), h = row / length % heads, l = row % length;
      rotate_row(x_data + b * x.stride(0) + h * x.stride(1) + l * x.stride(2), cos_data + l * dim,
                 sin_data + l * dim, dim, out_data + row * dim);
    }
  });
  return out;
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
}  // namespace

bool cpu_float32(std::initializer_list<const torch::Tensor*> tensors) {
  for (const auto* t : tensors) {
    if (!t->device().is_cpu() || t->scalar_type() != torch::kFloat) return false;
  }
  return true;
}

torch::Tensor blocked_attention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                                const torch::Tensor& key_bias) {
  const int64_t batch = q.size(0), heads = q.size(1), queries = q.size(2), keys = k.size(2), dim = q.size(3);
  const auto bias = key_bias.defined() ? key_bias.to(torch::kFloat).contiguous() : torch::Tensor();
  auto out = torch::empty({batch, queries, heads, dim}, q.options());
  const auto out_heads = out.transpose(1, 2);  // (B, heads, Lq, d) over out's memory
  const int64_t blocks = (queries + kQueryBlock - 1) / kQueryBlock;
  at::parallel_for(0, batch * heads * blocks, 1, [&](int64_t begin, int64_t end) {
    std::vector<float> buffer(static_cast<size_t>(std::min(kQueryBlock, queries) * keys));
    for (int64_t task = begin; task < end; ++task) {
      const int64_t b = task / (heads * blocks), h = task / blocks % heads, first = task % blocks * kQueryBlock;
      const int64_t rows = std::min(kQueryBlock, queries - first);
      auto scores = torch::from_blob(buffer.data(), {rows, keys}, q.options());
      // The products run on this task's thread: BLAS does not start threads of its own inside
      // a parallel region.
      at::mm_out(scores, matrix_at(q, b, h, first, rows, dim), matrix_at(k, b, h, 0, keys, dim).t());
      softmax_rows(buffer.data(), rows, keys, bias.defined() ? bias.data_ptr<float>() + b * keys : nullptr);
      auto rows_out = matrix_at(out_heads, b, h, first, rows, dim);
      at::mm_out(rows_out, scores, matrix_at(v, b, h, 0, keys, dim));
    }
  });
  return out.flatten(2);
}


torch::Tensor rotate_pairs(const torch::Tensor& x, const torch::Tensor& cos, const torch::Tensor& sin) {
  return RotatePairs::apply(x, cos.contiguous(), sin.contiguous());
}

}  // namespace troupe::tcdiff
