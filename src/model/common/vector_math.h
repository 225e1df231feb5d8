#pragma once
// Small float loops for the CPU kernels of both networks (the DBN's attention and LSTM, the
// denoiser's blocked attention). Written so that GCC vectorises them: explicit partial sums instead of
// reassociation, and an exp of plain arithmetic instead of libm calls. Include only from
// sources built with -fno-trapping-math (see src/model/dbn/CMakeLists.txt); without it GCC keeps the clamps
// as branches and the loops around them stay scalar.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "core/vector_clones.h"

namespace troupe::model::vector_math {

// Independent partial sums let the compiler keep several vector accumulators without
// reassociating floating-point additions on its own.
constexpr int64_t kLanes = 16;

// One vector of kLanes floats (GCC's vector extension), for loops whose sums must stay in
// registers: the compiler keeps arrays of these in vector registers where it would spill plain
// float arrays. The helpers are always inlined, so the argument-passing ABI GCC warns about
// (-Wpsabi, for the baseline clone) never occurs; sources defining their own helpers on Lanes
// build with -Wno-psabi.
using Lanes = float __attribute__((vector_size(kLanes * sizeof(float))));

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
TROUPE_INLINE Lanes load_lanes(const float* p) {
  Lanes v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

TROUPE_INLINE float lane_sum(Lanes v) {
  float sum = 0.0f;
  for (int64_t b = 0; b < kLanes; ++b) sum += v[b];
  return sum;
}

// The largest of x[0..n). On whole vectors: GCC left the same loop over a float array scalar
// (16 vmaxss per step; docs/tcdiff_kernels.md, "Softmax helpers").
TROUPE_INLINE float max_of(const float* x, int64_t n) {
  float max = -std::numeric_limits<float>::infinity();
  int64_t i = 0;
  if (n >= kLanes) {
    Lanes lanes = load_lanes(x);
    for (i = kLanes; i + kLanes <= n; i += kLanes) {
      const Lanes next = load_lanes(x + i);
      lanes = lanes < next ? next : lanes;
    }
    for (int64_t b = 0; b < kLanes; ++b) max = std::max(max, lanes[b]);
  }
  for (; i < n; ++i) max = std::max(max, x[i]);
  return max;
}
#pragma GCC diagnostic pop

TROUPE_INLINE float dot(const float* __restrict x, const float* __restrict y, int64_t n) {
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
TROUPE_INLINE void axpy(float a, const float* __restrict x, float* __restrict y, int64_t n) {
  for (int64_t j = 0; j < n; ++j) y[j] += a * x[j];
}

// e^x for x <= 0, relative error ~1e-7: e^x = 2^n e^r with n = round(x / ln 2), |r| <= ln(2)/2,
// e^r by its Taylor series to r^7 (truncation < 6e-9). Plain arithmetic, so loops over it
// vectorise (libm's expf is one call per score). Below -87, 2^n would leave the normal range, and
// the result is 0 (e^-87 = 1.6e-38): masked scores of -inf then weigh exactly nothing.
TROUPE_INLINE float exp_nonpositive(float x) {
  const bool underflows = x < -87.0f;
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
  return underflows ? 0.0f : p * two_to_n;
}

// x[r][j] <- e^(x[r][j] - shift[r]) for x[r][j] <= shift[r] in each of R rows, sums[r] their
// sum. The last n % kLanes values of a row go through one more whole vector, padded with -inf
// (whose exponential is 0), instead of one at a time, which had taken a sizeable share of a
// softmax's time. Rows taken together overlap their final reductions, whose latency one row
// alone waits on (docs/tcdiff_kernels.md, "Softmax helpers").
template <int R>
TROUPE_INLINE void exponentiate_and_sum_rows(float* const (&x)[R], int64_t n, const float (&shift)[R],
                                             float (&sums)[R]) {
  float lanes[R][kLanes] = {};
  int64_t j = 0;
  for (; j + kLanes <= n; j += kLanes) {
    for (int64_t b = 0; b < kLanes; ++b) {
      for (int r = 0; r < R; ++r) {
        x[r][j + b] = exp_nonpositive(x[r][j + b] - shift[r]);
        lanes[r][b] += x[r][j + b];
      }
    }
  }
  if (j < n) {
    for (int r = 0; r < R; ++r) {
      float tail[kLanes];
      for (int64_t b = 0; b < kLanes; ++b) {
        tail[b] = exp_nonpositive((j + b < n ? x[r][j + b] : -std::numeric_limits<float>::infinity()) - shift[r]);
        lanes[r][b] += tail[b];
      }
      std::copy(tail, tail + (n - j), x[r] + j);
    }
  }
  for (int r = 0; r < R; ++r) {
    sums[r] = 0.0f;
    for (float lane : lanes[r]) sums[r] += lane;
  }
}

TROUPE_INLINE float exponentiate_and_sum(float* x, int64_t n, float shift) {
  float sum[1];
  exponentiate_and_sum_rows<1>({x}, n, {shift}, sum);
  return sum[0];
}

// The logistic function, 1 / (1 + e^-x), through e^-|x| so that exp never overflows.
TROUPE_INLINE float sigmoid(float x) {
  const float e = exp_nonpositive(-std::abs(x));
  return (x >= 0.0f ? 1.0f : e) / (1.0f + e);
}

// tanh x = sign(x) (1 - e^-2|x|) / (1 + e^-2|x|).
TROUPE_INLINE float tanh(float x) {
  const float e = exp_nonpositive(-2.0f * std::abs(x));
  return std::copysign((1.0f - e) / (1.0f + e), x);
}

}  // namespace troupe::model::vector_math
