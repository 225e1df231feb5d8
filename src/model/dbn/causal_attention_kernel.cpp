// Built with -fno-trapping-math (see CMakeLists.txt): without it GCC keeps the clamp in
// exp_nonpositive as a branch and none of the loops over keys vectorise.
#include "model/dbn/causal_attention_kernel.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace troupe::dbn::kernel {

namespace {

// The entry points are cloned for AVX2 + FMA (chosen at load time by CPU features) and for the
// baseline instruction set.
#if defined(__x86_64__)
#define TROUPE_VECTOR_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define TROUPE_VECTOR_CLONES
#endif
// Helpers are inlined into each clone so that they are compiled for its instruction set.
#define TROUPE_INLINE [[gnu::always_inline]] inline

// Independent partial sums let the compiler keep several vector accumulators without
// reassociating floating-point additions on its own.
constexpr int64_t kLanes = 16;

TROUPE_INLINE float max_of(const float* x, int64_t n) {
  float lanes[kLanes];
  std::fill(lanes, lanes + kLanes, -std::numeric_limits<float>::infinity());
  int64_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    for (int64_t b = 0; b < kLanes; ++b) lanes[b] = std::max(lanes[b], x[i + b]);
  }
  for (; i < n; ++i) lanes[0] = std::max(lanes[0], x[i]);
  return *std::max_element(lanes, lanes + kLanes);
}

TROUPE_INLINE float dot(const float* x, const float* y, int64_t n) {
  float lanes[kLanes] = {};
  int64_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    for (int64_t b = 0; b < kLanes; ++b) lanes[b] += x[i + b] * y[i + b];
  }
  for (; i < n; ++i) lanes[0] += x[i] * y[i];
  float sum = 0.0f;
  for (float lane : lanes) sum += lane;
  return sum;
}

TROUPE_INLINE float sum_of(const float* x, int64_t n) {
  float lanes[kLanes] = {};
  int64_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    for (int64_t b = 0; b < kLanes; ++b) lanes[b] += x[i + b];
  }
  for (; i < n; ++i) lanes[0] += x[i];
  float sum = 0.0f;
  for (float lane : lanes) sum += lane;
  return sum;
}

// y[j] += a * x[j]
TROUPE_INLINE void axpy(float a, const float* x, float* y, int64_t n) {
  for (int64_t j = 0; j < n; ++j) y[j] += a * x[j];
}

// e^x for x <= 0, relative error ~1e-7: e^x = 2^n e^r with n = round(x / ln 2), |r| <= ln(2)/2,
// e^r by its Taylor series to r^7 (truncation < 6e-9). Plain arithmetic, so loops over it
// vectorise (libm's expf is one call per score). Below -87, 2^n would leave the normal range;
// e^-87 = 1.6e-38 is zero to a softmax whose largest weight is 1.
TROUPE_INLINE float exp_nonpositive(float x) {
  x = std::max(x, -87.0f);
  constexpr float kRound = 12582912.0f;  // 1.5 * 2^23: adding and subtracting it rounds to nearest
  const float n = (x * 1.44269504088896341f + kRound) - kRound;
  const float r = (x - n * 0.693359375f) + n * 2.12194440e-4f;  // ln 2 in two parts (Cody-Waite)
  float p = 1.0f / 5040.0f;
  p = p * r + 1.0f / 720.0f;
  p = p * r + 1.0f / 120.0f;
  p = p * r + 1.0f / 24.0f;
  p = p * r + 1.0f / 6.0f;
  p = p * r + 0.5f;
  p = p * r + 1.0f;
  p = p * r + 1.0f;
  const int32_t bits = (static_cast<int32_t>(n) + 127) << 23;
  float two_to_n;
  std::memcpy(&two_to_n, &bits, sizeof two_to_n);
  return p * two_to_n;
}

// x -> e^(x - shift) over a row, in place.
TROUPE_INLINE void exponentiate(float* s, int64_t n, float shift) {
  for (int64_t j = 0; j < n; ++j) s[j] = exp_nonpositive(s[j] - shift);
}

// s[j] = q . k_j + B[t - frame of j] over the keys visible at frame t.
TROUPE_INLINE void score_row(const HeadKeys& keys, const float* q, int64_t dim, int64_t t, float* s) {
  const int64_t n = keys.visible(t);
  const float* bias = keys.bias_for(t);
  std::copy(bias, bias + n, s);
  for (int64_t c = 0; c < dim; ++c) axpy(q[c], keys.key_channel(c), s, n);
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

TROUPE_VECTOR_CLONES
void attention_forward(const HeadQueries& queries, const HeadKeys& keys, float* out, float* log_sum_exp) {
  const int64_t dim = queries.dim;
  std::vector<float> scores(static_cast<size_t>(keys.size()));
  float* s = scores.data();
  for (int64_t i = 0; i < queries.tokens; ++i) {
    const int64_t t = i % queries.frames, n = keys.visible(t);
    score_row(keys, queries.q + i * dim, dim, t, s);
    const float max = max_of(s, n);
    exponentiate(s, n, max);
    const float total = sum_of(s, n);
    log_sum_exp[i] = max + std::log(total);
    for (int64_t c = 0; c < dim; ++c) out[i * dim + c] = dot(s, keys.value_channel(c), n) / total;
  }
}

// With p = softmax(s): dV += p dO, dp = dO . v, ds = p (dp - dO . O), dq = ds k, dk += ds q, dB += ds.
TROUPE_VECTOR_CLONES
void attention_backward(const HeadQueries& queries, const HeadKeys& keys, const float* out, const float* log_sum_exp,
                        const float* d_out, HeadGradients& grad) {
  const int64_t dim = queries.dim, size = keys.size();
  std::vector<float> p_buffer(static_cast<size_t>(size)), ds_buffer(p_buffer.size());
  float *p = p_buffer.data(), *ds = ds_buffer.data();
  for (int64_t i = 0; i < queries.tokens; ++i) {
    const int64_t t = i % queries.frames, n = keys.visible(t);
    const float *qi = queries.q + i * dim, *doi = d_out + i * dim;
    score_row(keys, qi, dim, t, p);
    exponentiate(p, n, log_sum_exp[i]);
    std::fill(ds, ds + n, 0.0f);
    for (int64_t c = 0; c < dim; ++c) {
      axpy(doi[c], keys.value_channel(c), ds, n);  // dp so far
      axpy(doi[c], p, grad.dvt.data() + c * size, n);
    }
    const float d_out_dot_out = dot(doi, out + i * dim, dim);
    for (int64_t j = 0; j < n; ++j) ds[j] = p[j] * (ds[j] - d_out_dot_out);
    // The visible keys' bias entries are the last n of the layout (bias_for(t) = start + size - n).
    axpy(1.0f, ds, grad.d_bias.data() + (size - n), n);
    for (int64_t c = 0; c < dim; ++c) {
      axpy(qi[c], ds, grad.dkt.data() + c * size, n);
      grad.dq[i * dim + c] = dot(ds, keys.key_channel(c), n);
    }
  }
}

}  // namespace troupe::dbn::kernel
