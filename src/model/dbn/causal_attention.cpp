#include "model/dbn/causal_attention.h"

#include <ATen/Parallel.h>

#include <limits>
#include <vector>

#include "model/common/ops.h"
#include "model/dancer_mask.h"
#include "model/dbn/causal_attention_kernel.h"

namespace troupe::dbn {

namespace {

// In the libtorch-operation version the mask zeroes about half of the scores, so query frames
// go in chunks that each score only the key frames up to their own last frame (3/8 of the
// scores skipped with 4 chunks).
constexpr int64_t kQueryChunks = 4;

// (heads, T, T): B at each (query frame, key frame) lag, -inf where the key frame is later
// (mask_ij of Eq. 3). Lag 0 is always allowed, so no row is fully masked.
torch::Tensor lag_bias_matrix(const torch::Tensor& lag_bias, int64_t frames) {
  const auto frame = torch::arange(frames, lag_bias.options().dtype(torch::kLong));
  const auto lag = frame.unsqueeze(1) - frame.unsqueeze(0);
  return lag_bias.index_select(1, lag.clamp_min(0).flatten())
      .view({lag_bias.size(0), frames, frames})
      .masked_fill(lag < 0, -std::numeric_limits<float>::infinity());
}

// The real dancers of each sample, which are the only keys.
std::vector<std::vector<int64_t>> key_dancers_of(const torch::Tensor& present) {
  const auto mask = present.to(torch::kCPU, torch::kBool).contiguous();
  const auto accessor = mask.accessor<bool, 2>();
  std::vector<std::vector<int64_t>> keys(static_cast<size_t>(mask.size(0)));
  for (int64_t b = 0; b < mask.size(0); ++b) {
    for (int64_t c = 0; c < mask.size(1); ++c) {
      if (accessor[b][c]) keys[static_cast<size_t>(b)].push_back(c);
    }
  }
  return keys;
}

// (heads, W) -> (heads, T) with [h, T - 1 - l] = B[h, l], contiguous.
torch::Tensor reversed_bias_of(const torch::Tensor& lag_bias, int64_t frames) {
  return lag_bias.narrow(1, 0, frames).flip({1}).contiguous();
}

// The kernel writes (B, heads, N, d) tensors whose memory is (B, N, heads, d): the layout the
// linear layers produce and consume, so that splitting and merging heads needs no copies. It
// reads q and the output gradient in that layout. Returns x in it, x itself when it is already.
torch::Tensor token_major(const torch::Tensor& x) { return x.transpose(1, 2).contiguous().transpose(1, 2); }

// k and v may be any layout with adjacent channels that they share, such as two halves of one
// (B, N, 2 * heads * d) product: the kernel gathers them into its own layout anyway.
std::pair<torch::Tensor, torch::Tensor> keys_values_layout(const torch::Tensor& k, const torch::Tensor& v) {
  if (k.stride(3) == 1 && k.strides() == v.strides()) return {k, v};
  return {token_major(k), token_major(v)};
}

torch::Tensor empty_token_major(const torch::Tensor& like) {
  return torch::empty({like.size(0), like.size(2), like.size(1), like.size(3)}, like.options()).transpose(1, 2);
}

// HeadKeys' layout back to token rows for dk and dv, and per frame lag for B (reversed).
void scatter_key_gradients(const kernel::HeadKeys& keys, const kernel::HeadGradients& grad, int64_t dim,
                           int64_t row_stride, float* dk, float* dv, float* d_reversed_bias) {
  for (int64_t j = 0; j < keys.size(); ++j) {
    const int64_t token = keys.token_of(j);
    for (int64_t c = 0; c < dim; ++c) {
      dk[token * row_stride + c] = grad.dkt[static_cast<size_t>(c * keys.size() + j)];
      dv[token * row_stride + c] = grad.dvt[static_cast<size_t>(c * keys.size() + j)];
    }
    d_reversed_bias[keys.frame_of(j)] += grad.d_bias[static_cast<size_t>(j)];
  }
}

// Where one (sample, head) task's rows start: in the token-major tensors of the queries' shape
// (q, out, d_out, dq), in k and v, and in the token-major dk and dv.
struct TaskOffsets {
  int64_t queries = 0, keys = 0, key_gradients = 0;
};

// Runs `work(task, offsets, queries, keys)` for every (sample, head) task in parallel; q is token
// major, k and v share a layout (keys_values_layout). q may hold the last frames of every dancer
// only (causal_trajectory_attention).
template <typename Work>
void for_each_head(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                   const torch::Tensor& reversed_bias, const std::vector<std::vector<int64_t>>& key_dancers,
                   int64_t frames, const Work& work) {
  const int64_t heads = q.size(1), query_tokens = q.size(2), key_tokens = k.size(2), dim = q.size(3);
  const int64_t query_frames = query_tokens / (key_tokens / frames);
  const float *q_data = q.data_ptr<float>(), *k_data = k.data_ptr<float>(), *v_data = v.data_ptr<float>();
  const float* bias_data = reversed_bias.data_ptr<float>();
  const int64_t row_stride = heads * dim;
  at::parallel_for(0, q.size(0) * heads, 1, [&](int64_t begin, int64_t end) {
    for (int64_t task = begin; task < end; ++task) {
      const int64_t sample = task / heads, head = task % heads;
      const TaskOffsets offsets{sample * query_tokens * row_stride + head * dim,
                                sample * k.stride(0) + head * k.stride(1),
                                sample * key_tokens * row_stride + head * dim};
      const kernel::HeadKeys keys(k_data + offsets.keys, v_data + offsets.keys, bias_data + head * frames,
                                  key_dancers[static_cast<size_t>(sample)], frames, dim, k.stride(2));
      work(task, offsets,
           kernel::HeadQueries{query_frames, dim, query_tokens, q_data + offsets.queries, frames - query_frames,
                               row_stride},
           keys);
    }
  });
}

class FusedCausalAttention : public torch::autograd::Function<FusedCausalAttention> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& q_in,
                               const torch::Tensor& k_in, const torch::Tensor& v_in, const torch::Tensor& lag_bias,
                               const torch::Tensor& present, int64_t frames) {
    const auto q = token_major(q_in);
    const auto [k, v] = keys_values_layout(k_in, v_in);
    const auto reversed_bias = reversed_bias_of(lag_bias, frames);
    auto out = empty_token_major(q);
    auto log_sum_exp = torch::empty({q.size(0), q.size(1), q.size(2)}, q.options());
    const int64_t tokens = q.size(2);
    float *out_data = out.data_ptr<float>(), *lse_data = log_sum_exp.data_ptr<float>();
    for_each_head(q, k, v, reversed_bias, key_dancers_of(present), frames,
                  [&](int64_t task, const TaskOffsets& offsets, const kernel::HeadQueries& queries,
                      const kernel::HeadKeys& keys) {
                    kernel::attention_forward(queries, keys, out_data + offsets.queries, lse_data + task * tokens);
                  });
    ctx->save_for_backward({q, k, v, reversed_bias, out, log_sum_exp, present});
    ctx->saved_data["frames"] = frames;
    ctx->saved_data["window"] = lag_bias.size(1);
    return out;
  }

  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx,
                                               torch::autograd::tensor_list grad_outputs) {
    const auto saved = ctx->get_saved_variables();
    const auto &q = saved[0], &k = saved[1], &v = saved[2], &reversed_bias = saved[3], &out = saved[4],
               &log_sum_exp = saved[5], &present = saved[6];
    const int64_t frames = ctx->saved_data["frames"].toInt(), window = ctx->saved_data["window"].toInt();
    const auto d_out = token_major(grad_outputs[0]);
    const int64_t batch = q.size(0), heads = q.size(1), tokens = q.size(2), dim = q.size(3);
    // Padding dancers' keys and values get no gradient, so dk and dv start at zero.
    auto dq = empty_token_major(q), dk = empty_token_major(k).zero_(), dv = empty_token_major(v).zero_();
    auto d_reversed_bias = torch::zeros({batch, heads, frames}, q.options());  // per task, summed below
    const float *out_data = out.data_ptr<float>(), *lse_data = log_sum_exp.data_ptr<float>(),
                *d_out_data = d_out.data_ptr<float>();
    float *dq_data = dq.data_ptr<float>(), *dk_data = dk.data_ptr<float>(), *dv_data = dv.data_ptr<float>(),
          *db_data = d_reversed_bias.data_ptr<float>();
    for_each_head(q, k, v, reversed_bias, key_dancers_of(present), frames,
                  [&](int64_t task, const TaskOffsets& offsets, const kernel::HeadQueries& queries,
                      const kernel::HeadKeys& keys) {
                    kernel::HeadGradients grad(keys, dim);
                    grad.dq = dq_data + offsets.queries;
                    kernel::attention_backward(queries, keys, out_data + offsets.queries, lse_data + task * tokens,
                                               d_out_data + offsets.queries, grad);
                    scatter_key_gradients(keys, grad, dim, heads * dim, dk_data + offsets.key_gradients,
                                          dv_data + offsets.key_gradients, db_data + task * frames);
                  });
    auto d_lag_bias = torch::zeros({heads, window}, q.options());
    d_lag_bias.narrow(1, 0, frames).copy_(d_reversed_bias.sum(0).flip({1}));
    return {dq, dk, dv, d_lag_bias, torch::Tensor(), torch::Tensor()};
  }
};

}  // namespace

torch::Tensor causal_trajectory_attention_reference(const torch::Tensor& q, const torch::Tensor& k,
                                                    const torch::Tensor& v, const torch::Tensor& lag_bias,
                                                    const torch::Tensor& present, int64_t frames) {
  const auto batch = q.size(0), heads = q.size(1), dancers = k.size(2) / frames, dim = q.size(3);
  const auto query_frames = q.size(2) / dancers, first_query_frame = frames - query_frames;
  const auto q5 = q.reshape({batch, heads, dancers, query_frames, dim});
  const auto k5 = k.reshape({batch, heads, dancers, frames, dim});
  const auto v5 = v.reshape({batch, heads, dancers, frames, dim});
  const auto bias = lag_bias_matrix(lag_bias, frames);
  // Padding dancers as keys: (B, C) -> (B, 1, 1, 1, C, 1) over the score layout below.
  const auto key_bias = model::absent_key_bias(present, q.options());
  const auto dancer_bias = key_bias.defined() ? key_bias.view({batch, 1, 1, 1, dancers, 1}) : torch::Tensor();
  const auto chunk = (query_frames + kQueryChunks - 1) / kQueryChunks;
  std::vector<torch::Tensor> outputs;
  for (int64_t first = 0; first < query_frames; first += chunk) {
    const auto count = std::min(chunk, query_frames - first), seen = first_query_frame + first + count;
    const auto qc = q5.narrow(3, first, count).reshape({batch, heads, dancers * count, dim});
    const auto kc = k5.narrow(3, 0, seen).reshape({batch, heads, dancers * seen, dim});
    const auto vc = v5.narrow(3, 0, seen).reshape({batch, heads, dancers * seen, dim});
    // (B, heads, C, count, C, seen) + (1, heads, 1, count, 1, seen). Out of place: an in-place add
    // on this view would make autograd copy the whole score gradient.
    const auto chunk_bias =
        bias.narrow(1, first_query_frame + first, count).narrow(2, 0, seen).unsqueeze(0).unsqueeze(2).unsqueeze(4);
    auto scores =
        torch::matmul(qc, kc.transpose(-2, -1)).view({batch, heads, dancers, count, dancers, seen}) + chunk_bias;
    if (dancer_bias.defined()) scores = scores + dancer_bias;
    const auto weights = torch::softmax(scores.view({batch, heads, dancers * count, dancers * seen}), -1);
    outputs.push_back(torch::matmul(weights, vc).view({batch, heads, dancers, count, dim}));
  }
  return torch::cat(outputs, 3).reshape({batch, heads, dancers * query_frames, dim});
}

torch::Tensor causal_trajectory_attention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                                          const torch::Tensor& lag_bias, const torch::Tensor& present, int64_t frames) {
  if (!ops::causal_attention_kernel(q, k, v, lag_bias)) {
    return causal_trajectory_attention_reference(q, k, v, lag_bias, present, frames);
  }
  const auto keys = present.defined() ? present : torch::ones({q.size(0), k.size(2) / frames}, torch::kBool);
  return FusedCausalAttention::apply(q, k, v, lag_bias, keys, frames);
}

}  // namespace troupe::dbn
