#include "model/dbn/causal_attention_kernel.h"

#include <cmath>
#include <cstring>
#include <limits>

#include "model/common/vector_math.h"

namespace troupe::dbn::kernel {
using namespace model::vector_math;

namespace {

// x -> e^(x - shift) over a row, in place.
TROUPE_INLINE void exponentiate(float* s, int64_t n, float shift) {
  for (int64_t j = 0; j < n; ++j) s[j] = exp_nonpositive(s[j] - shift);
}

// The channel loops below run over `dim`, a compile-time constant in the instantiations for
// the usual head widths (kDim = 8, 16, 32; every built-in config uses 8). The compiler then
// unrolls the channel sums inside the loops over keys (scores, dp), and those loops vectorise.
// kDim = 0 serves any other width, correctly but with those two loops scalar.
template <int64_t kDim>
TROUPE_INLINE int64_t channels(int64_t runtime_dim) {
  return kDim > 0 ? kDim : runtime_dim;
}

// s[j] = B[t - frame of j] + q . k_j over the keys visible at frame t.
template <int64_t kDim>
TROUPE_INLINE void score_row(const HeadKeys& keys, const float* q, int64_t runtime_dim, int64_t t, float* s) {
  const int64_t dim = channels<kDim>(runtime_dim), n = keys.visible(t), stride = keys.stride();
  const float *bias = keys.bias_for(t), *k = keys.key_channel(0);
  for (int64_t j = 0; j < n; ++j) {
    float score = bias[j];
    for (int64_t c = 0; c < dim; ++c) score += q[c] * k[c * stride + j];
    s[j] = score;
  }
}

// out[c] = sum_j w[j] x[c * stride + j] over j < n, for each channel c.
TROUPE_INLINE void weighted_channel_sums(const float* w, const float* x, int64_t stride, int64_t n, int64_t dim,
                                         float* out) {
  for (int64_t c = 0; c < dim; ++c) out[c] = dot(w, x + c * stride, n);
}

// The queries of one frame (one per dancer) see the same keys with the same bias, so the forward
// pass takes up to kMaxRows of them at a time: each key and value channel is loaded once for the
// whole group instead of once per query. Its loops run over whole blocks of kLanes keys (HeadKeys
// pads its channels), with explicit vectors so that the group's sums stay in registers.
constexpr int64_t kMaxRows = 5;
static_assert(kKeyBlock == kLanes, "one padded key block is one vector");

TROUPE_INLINE Lanes max_lanes(Lanes a, Lanes b) { return a > b ? a : b; }

TROUPE_INLINE float lane_max(Lanes v) {
  float max = v[0];
  for (int64_t b = 1; b < kLanes; ++b) max = std::max(max, v[b]);
  return max;
}

// s[r * stride + j] = B[t - frame of j] + q_r . k_j for the group's rows r over the keys visible
// at t, and each row's maximum (the softmax's shift) in the same pass; the padding keys of the
// last block get -inf, so that they weigh nothing.
template <int64_t kDim, int64_t kRows>
TROUPE_INLINE void score_rows(const HeadKeys& keys, const float* const* q_rows, int64_t t, float* s, float* maxima) {
  const int64_t n = keys.visible(t), blocks_end = keys.padded(n), stride = keys.stride();
  const float* bias = keys.bias_for(t);
  constexpr float kMinusInfinity = -std::numeric_limits<float>::infinity();
  Lanes padding;  // added to the last block's scores
  for (int64_t b = 0; b < kLanes; ++b) padding[b] = n % kLanes == 0 || b < n % kLanes ? 0.0f : kMinusInfinity;
  Lanes row_max[kRows];
  for (int64_t r = 0; r < kRows; ++r) row_max[r] = Lanes{} + kMinusInfinity;
  for (int64_t j = 0; j < blocks_end; j += kLanes) {
    Lanes score[kRows];
    const Lanes start = j + kLanes < blocks_end ? load_lanes(bias + j) : load_lanes(bias + j) + padding;
    for (int64_t r = 0; r < kRows; ++r) score[r] = start;
    for (int64_t c = 0; c < kDim; ++c) {
      const Lanes kc = load_lanes(keys.key_channel(c) + j);
      for (int64_t r = 0; r < kRows; ++r) score[r] += q_rows[r][c] * kc;
    }
    for (int64_t r = 0; r < kRows; ++r) {
      row_max[r] = max_lanes(row_max[r], score[r]);
      std::memcpy(s + r * stride + j, &score[r], sizeof(Lanes));
    }
  }
  for (int64_t r = 0; r < kRows; ++r) maxima[r] = lane_max(row_max[r]);
}

// x -> e^(x - shift) over whole blocks of a row, in place; returns their sum.
TROUPE_INLINE float exponentiate_blocks(float* s, int64_t blocks_end, float shift) {
  Lanes total = {};
  for (int64_t j = 0; j < blocks_end; j += kLanes) {
    Lanes e = load_lanes(s + j);
    for (int64_t b = 0; b < kLanes; ++b) e[b] = exp_nonpositive(e[b] - shift);
    total += e;
    std::memcpy(s + j, &e, sizeof e);
  }
  return lane_sum(total);
}

// out_r[c] = sum_j w[r * stride + j] v_j[c] over the padded blocks, for the group's rows r,
// two channels at a time: every load of a value block feeds kRows sums.
template <int64_t kDim, int64_t kRows>
TROUPE_INLINE void weighted_values_rows(const HeadKeys& keys, const float* w, int64_t blocks_end,
                                        float* const* out_rows) {
  static_assert(kDim % 2 == 0, "channel pairs");
  const int64_t stride = keys.stride();
  for (int64_t c = 0; c < kDim; c += 2) {
    Lanes even[kRows] = {}, odd[kRows] = {};
    for (int64_t j = 0; j < blocks_end; j += kLanes) {
      const Lanes v_even = load_lanes(keys.value_channel(c) + j), v_odd = load_lanes(keys.value_channel(c + 1) + j);
      for (int64_t r = 0; r < kRows; ++r) {
        const Lanes p = load_lanes(w + r * stride + j);
        even[r] += p * v_even;
        odd[r] += p * v_odd;
      }
    }
    for (int64_t r = 0; r < kRows; ++r) {
      out_rows[r][c] = lane_sum(even[r]);
      out_rows[r][c + 1] = lane_sum(odd[r]);
    }
  }
}

// Rows d0 .. d0 + kRows - 1 of query frame t (tokens d * frames + t): scores, softmax, weighted values.
template <int64_t kDim, int64_t kRows>
TROUPE_INLINE void forward_group(const HeadQueries& queries, const HeadKeys& keys, int64_t t, int64_t d0, float* s,
                                 float* out, float* log_sum_exp) {
  const int64_t key_frame = queries.first_frame + t;
  const int64_t blocks_end = keys.padded(keys.visible(key_frame)), stride = keys.stride();
  const float* q_rows[kRows];
  float* out_rows[kRows];
  for (int64_t r = 0; r < kRows; ++r) {
    const int64_t i = (d0 + r) * queries.frames + t;
    q_rows[r] = queries.q + i * queries.row_stride;
    out_rows[r] = out + i * queries.row_stride;
  }
  float maxima[kRows], totals[kRows];
  score_rows<kDim, kRows>(keys, q_rows, key_frame, s, maxima);
  for (int64_t r = 0; r < kRows; ++r) {
    totals[r] = exponentiate_blocks(s + r * stride, blocks_end, maxima[r]);  // the padding's -inf becomes 0
    log_sum_exp[(d0 + r) * queries.frames + t] = maxima[r] + std::log(totals[r]);
  }
  weighted_values_rows<kDim, kRows>(keys, s, blocks_end, out_rows);
  for (int64_t r = 0; r < kRows; ++r) {
    for (int64_t c = 0; c < kDim; ++c) out_rows[r][c] /= totals[r];
  }
}

// The one-query-at-a-time forward pass, for head widths without a compiled instantiation.
TROUPE_INLINE void forward_rows_any_width(const HeadQueries& queries, const HeadKeys& keys, float* out,
                                          float* log_sum_exp) {
  const int64_t dim = queries.dim;
  std::vector<float> scores(static_cast<size_t>(keys.size()));
  float* s = scores.data();
  for (int64_t i = 0; i < queries.tokens; ++i) {
    const int64_t t = queries.key_frame(i), n = keys.visible(t);
    score_row<0>(keys, queries.q + i * queries.row_stride, dim, t, s);
    const float max = max_of(s, n);
    exponentiate(s, n, max);
    const float total = sum_of(s, n);
    log_sum_exp[i] = max + std::log(total);
    float* oi = out + i * queries.row_stride;
    weighted_channel_sums(s, keys.value_channel(0), keys.stride(), n, dim, oi);
    for (int64_t c = 0; c < dim; ++c) oi[c] /= total;
  }
}

template <int64_t kDim>
TROUPE_INLINE void forward_rows(const HeadQueries& queries, const HeadKeys& keys, float* out, float* log_sum_exp) {
  const int64_t query_dancers = queries.tokens / queries.frames;
  std::vector<float> scores(static_cast<size_t>(kMaxRows * keys.stride()));
  float* s = scores.data();
  for (int64_t t = 0; t < queries.frames; ++t) {
    for (int64_t d0 = 0; d0 < query_dancers; d0 += kMaxRows) {
      switch (std::min(kMaxRows, query_dancers - d0)) {
        case 1: forward_group<kDim, 1>(queries, keys, t, d0, s, out, log_sum_exp); break;
        case 2: forward_group<kDim, 2>(queries, keys, t, d0, s, out, log_sum_exp); break;
        case 3: forward_group<kDim, 3>(queries, keys, t, d0, s, out, log_sum_exp); break;
        case 4: forward_group<kDim, 4>(queries, keys, t, d0, s, out, log_sum_exp); break;
        default: forward_group<kDim, kMaxRows>(queries, keys, t, d0, s, out, log_sum_exp); break;
      }
    }
  }
}

// With p = softmax(s): dV += p dO, dp = dO . v, ds = p (dp - dO . O), dq = ds k, dk += ds q, dB += ds.
template <int64_t kDim>
TROUPE_INLINE void backward_rows(const HeadQueries& queries, const HeadKeys& keys, const float* out,
                                 const float* log_sum_exp, const float* d_out, HeadGradients& grad) {
  const int64_t dim = channels<kDim>(queries.dim), size = keys.size();
  std::vector<float> p_buffer(static_cast<size_t>(size)), ds_buffer(p_buffer.size());
  float *p = p_buffer.data(), *ds = ds_buffer.data();
  const float* v = keys.value_channel(0);
  float *dkt = grad.dkt.data(), *dvt = grad.dvt.data();
  for (int64_t i = 0; i < queries.tokens; ++i) {
    const int64_t t = queries.key_frame(i), n = keys.visible(t);
    const int64_t row = i * queries.row_stride;
    const float *qi = queries.q + row, *doi = d_out + row;
    score_row<kDim>(keys, qi, dim, t, p);
    exponentiate(p, n, log_sum_exp[i]);
    const float d_out_dot_out = dot(doi, out + row, dim);
    for (int64_t j = 0; j < n; ++j) {
      float dp = 0.0f;
      for (int64_t c = 0; c < dim; ++c) dp += doi[c] * v[c * keys.stride() + j];
      ds[j] = p[j] * (dp - d_out_dot_out);
    }
    // Separate passes per output array: one loop writing all of them does not vectorise.
    for (int64_t c = 0; c < dim; ++c) axpy(doi[c], p, dvt + c * size, n);
    for (int64_t c = 0; c < dim; ++c) axpy(qi[c], ds, dkt + c * size, n);
    // The visible keys' bias entries are the last n of the layout (see HeadKeys::bias_for).
    axpy(1.0f, ds, grad.d_bias.data() + (size - n), n);
    weighted_channel_sums(ds, keys.key_channel(0), keys.stride(), n, dim, grad.dq + row);
  }
}

}  // namespace

HeadKeys::HeadKeys(const float* k, const float* v, const float* reversed_bias,
                   const std::vector<int64_t>& key_dancers, int64_t frames, int64_t dim, int64_t row_stride)
    : frames_(frames),
      dancers_(static_cast<int64_t>(key_dancers.size())),
      size_(frames * dancers_),
      stride_(padded(size_)),
      key_dancers_(key_dancers),
      kt_(static_cast<size_t>(dim * stride_), 0.0f),
      vt_(kt_.size(), 0.0f),
      bias_(static_cast<size_t>(size_ + kKeyBlock), 0.0f) {
  for (int64_t j = 0; j < size_; ++j) {
    const int64_t token = token_of(j);
    for (int64_t c = 0; c < dim; ++c) {
      kt_[static_cast<size_t>(c * stride_ + j)] = k[token * row_stride + c];
      vt_[static_cast<size_t>(c * stride_ + j)] = v[token * row_stride + c];
    }
    bias_[static_cast<size_t>(j)] = reversed_bias[frame_of(j)];
  }
}

HeadGradients::HeadGradients(const HeadKeys& keys, int64_t dim)
    : dkt(static_cast<size_t>(dim * keys.size()), 0.0f),
      dvt(dkt.size(), 0.0f),
      d_bias(static_cast<size_t>(keys.size()), 0.0f) {}

// Plain switches, not a generic dispatcher: the instantiations must be inlined into each
// clone to be compiled for its instruction set.
TROUPE_VECTOR_CLONES
void attention_forward(const HeadQueries& queries, const HeadKeys& keys, float* out, float* log_sum_exp) {
  switch (queries.dim) {
    case 8: return forward_rows<8>(queries, keys, out, log_sum_exp);
    case 16: return forward_rows<16>(queries, keys, out, log_sum_exp);
    case 32: return forward_rows<32>(queries, keys, out, log_sum_exp);
    default: return forward_rows_any_width(queries, keys, out, log_sum_exp);
  }
}

TROUPE_VECTOR_CLONES
void attention_backward(const HeadQueries& queries, const HeadKeys& keys, const float* out, const float* log_sum_exp,
                        const float* d_out, HeadGradients& grad) {
  switch (queries.dim) {
    case 8: return backward_rows<8>(queries, keys, out, log_sum_exp, d_out, grad);
    case 16: return backward_rows<16>(queries, keys, out, log_sum_exp, d_out, grad);
    case 32: return backward_rows<32>(queries, keys, out, log_sum_exp, d_out, grad);
    default: return backward_rows<0>(queries, keys, out, log_sum_exp, d_out, grad);
  }
}

}  // namespace troupe::dbn::kernel
