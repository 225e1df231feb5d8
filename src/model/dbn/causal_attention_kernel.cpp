#include "model/dbn/causal_attention_kernel.h"

#include <cmath>

#include "model/dbn/vector_math.h"

namespace troupe::dbn::kernel {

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
  const int64_t dim = channels<kDim>(runtime_dim), n = keys.visible(t), size = keys.size();
  const float *bias = keys.bias_for(t), *k = keys.key_channel(0);
  for (int64_t j = 0; j < n; ++j) {
    float score = bias[j];
    for (int64_t c = 0; c < dim; ++c) score += q[c] * k[c * size + j];
    s[j] = score;
  }
}

// out[c] = sum_j w[j] x[c * size + j] over j < n, for each channel c.
TROUPE_INLINE void weighted_channel_sums(const float* w, const float* x, int64_t size, int64_t n, int64_t dim,
                                         float* out) {
  for (int64_t c = 0; c < dim; ++c) out[c] = dot(w, x + c * size, n);
}

template <int64_t kDim>
TROUPE_INLINE void forward_rows(const HeadQueries& queries, const HeadKeys& keys, float* out, float* log_sum_exp) {
  const int64_t dim = channels<kDim>(queries.dim);
  std::vector<float> scores(static_cast<size_t>(keys.size()));
  float* s = scores.data();
  for (int64_t i = 0; i < queries.tokens; ++i) {
    const int64_t t = i % queries.frames, n = keys.visible(t);
    score_row<kDim>(keys, queries.q + i * dim, dim, t, s);
    const float max = max_of(s, n);
    exponentiate(s, n, max);
    const float total = sum_of(s, n);
    log_sum_exp[i] = max + std::log(total);
    float* oi = out + i * dim;
    weighted_channel_sums(s, keys.value_channel(0), keys.size(), n, dim, oi);
    for (int64_t c = 0; c < dim; ++c) oi[c] /= total;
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
    const int64_t t = i % queries.frames, n = keys.visible(t);
    const float *qi = queries.q + i * dim, *doi = d_out + i * dim;
    score_row<kDim>(keys, qi, dim, t, p);
    exponentiate(p, n, log_sum_exp[i]);
    const float d_out_dot_out = dot(doi, out + i * dim, dim);
    for (int64_t j = 0; j < n; ++j) {
      float dp = 0.0f;
      for (int64_t c = 0; c < dim; ++c) dp += doi[c] * v[c * size + j];
      ds[j] = p[j] * (dp - d_out_dot_out);
    }
    // Separate passes per output array: one loop writing all of them does not vectorise.
    for (int64_t c = 0; c < dim; ++c) axpy(doi[c], p, dvt + c * size, n);
    for (int64_t c = 0; c < dim; ++c) axpy(qi[c], ds, dkt + c * size, n);
    // The visible keys' bias entries are the last n of the layout (see HeadKeys::bias_for).
    axpy(1.0f, ds, grad.d_bias.data() + (size - n), n);
    weighted_channel_sums(ds, keys.key_channel(0), size, n, dim, grad.dq + i * dim);
  }
}

}  // namespace

HeadKeys::HeadKeys(const float* k, const float* v, const float* reversed_bias,
                   const std::vector<int64_t>& key_dancers, int64_t frames, int64_t dim)
    : frames_(frames),
      dancers_(static_cast<int64_t>(key_dancers.size())),
      size_(frames * dancers_),
      key_dancers_(key_dancers),
      kt_(static_cast<size_t>(dim * size_)),
      vt_(kt_.size()),
      bias_(static_cast<size_t>(size_)) {
  for (int64_t j = 0; j < size_; ++j) {
    const int64_t token = token_of(j);
    for (int64_t c = 0; c < dim; ++c) {
      kt_[static_cast<size_t>(c * size_ + j)] = k[token * dim + c];
      vt_[static_cast<size_t>(c * size_ + j)] = v[token * dim + c];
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
    default: return forward_rows<0>(queries, keys, out, log_sum_exp);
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
