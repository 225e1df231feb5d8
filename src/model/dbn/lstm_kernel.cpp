#include "model/dbn/lstm_kernel.h"

#include <algorithm>
#include <cstring>
#include <vector>

#include "model/common/vector_math.h"

namespace troupe::dbn::kernel {
using namespace model::vector_math;

namespace {

// A few sequences advance in lockstep, so that each row of W_hh, loaded once per step, feeds all
// of them, and their gate sums stay in registers across the whole h_prev . W_hh product.
constexpr int64_t kMaxGroup = 4;

// gates[s][j, j + kBlocks * kLanes) = gates_in[s] + h_prev[s] W_hh^T there, for the group's
// sequences s. kGroup * kBlocks independent sums hide the latency of the multiply-adds.
template <int64_t kGroup, int64_t kBlocks>
TROUPE_INLINE void recurrent_gate_blocks(const float* const* gates_in, const float* const* h_prev,
                                         const float* w_hh_t, int64_t hidden, int64_t j, float* const* gates) {
  const int64_t width = 4 * hidden;
  Lanes sum[kGroup][kBlocks];
  for (int64_t s = 0; s < kGroup; ++s) {
    for (int64_t b = 0; b < kBlocks; ++b) sum[s][b] = load_lanes(gates_in[s] + j + b * kLanes);
  }
  for (int64_t k = 0; k < hidden; ++k) {
    Lanes w[kBlocks];
    for (int64_t b = 0; b < kBlocks; ++b) w[b] = load_lanes(w_hh_t + k * width + j + b * kLanes);
    for (int64_t s = 0; s < kGroup; ++s) {
      for (int64_t b = 0; b < kBlocks; ++b) sum[s][b] += h_prev[s][k] * w[b];
    }
  }
  for (int64_t s = 0; s < kGroup; ++s) std::memcpy(gates[s] + j, sum[s], sizeof sum[s]);
}

// gates[s] = gates_in[s] + h_prev[s] W_hh^T for the group's sequences s; width = 4H.
template <int64_t kGroup>
TROUPE_INLINE void recurrent_gates(const float* const* gates_in, const float* const* h_prev, const float* w_hh_t,
                                   int64_t hidden, float* const* gates) {
  constexpr int64_t kWideBlocks = 4;
  const int64_t width = 4 * hidden;
  int64_t j = 0;
  for (; j + kWideBlocks * kLanes <= width; j += kWideBlocks * kLanes) {
    recurrent_gate_blocks<kGroup, kWideBlocks>(gates_in, h_prev, w_hh_t, hidden, j, gates);
  }
  for (; j + kLanes <= width; j += kLanes) recurrent_gate_blocks<kGroup, 1>(gates_in, h_prev, w_hh_t, hidden, j, gates);
  for (int64_t s = 0; s < kGroup; ++s) {  // widths that are not whole vectors
    for (int64_t tail = j; tail < width; ++tail) {
      float sum = gates_in[s][tail];
      for (int64_t k = 0; k < hidden; ++k) sum += h_prev[s][k] * w_hh_t[k * width + tail];
      gates[s][tail] = sum;
    }
  }
}

// c <- sigmoid(f) c + sigmoid(i) tanh(g), h = sigmoid(o) tanh(c), gate order i, f, g, o.
TROUPE_INLINE void update_cell(const float* gates, int64_t hidden, float* c, float* h) {
  const float *i = gates, *f = i + hidden, *g = f + hidden, *o = g + hidden;
  for (int64_t j = 0; j < hidden; ++j) {
    c[j] = sigmoid(f[j]) * c[j] + sigmoid(i[j]) * tanh(g[j]);
    h[j] = sigmoid(o[j]) * tanh(c[j]);
  }
}

// Sequences first .. first + kGroup - 1, all frames.
template <int64_t kGroup>
TROUPE_INLINE void lstm_group(const float* gates_in, const float* w_hh_t, int64_t first, int64_t frames,
                              int64_t hidden, float* out) {
  const int64_t width = 4 * hidden;
  const std::vector<float> h_zero(static_cast<size_t>(hidden), 0.0f);
  std::vector<float> gates(static_cast<size_t>(kGroup * width)), cells(static_cast<size_t>(kGroup * hidden), 0.0f);
  const float *in_rows[kGroup], *h_prev[kGroup];
  float* gate_rows[kGroup];
  for (int64_t s = 0; s < kGroup; ++s) {
    h_prev[s] = h_zero.data();
    gate_rows[s] = gates.data() + s * width;
  }
  for (int64_t t = 0; t < frames; ++t) {
    for (int64_t s = 0; s < kGroup; ++s) in_rows[s] = gates_in + ((first + s) * frames + t) * width;
    recurrent_gates<kGroup>(in_rows, h_prev, w_hh_t, hidden, gate_rows);
    for (int64_t s = 0; s < kGroup; ++s) {
      float* h = out + ((first + s) * frames + t) * hidden;
      update_cell(gate_rows[s], hidden, cells.data() + s * hidden, h);
      h_prev[s] = h;
    }
  }
}

}  // namespace

TROUPE_VECTOR_CLONES
void lstm_layer(const float* gates_in, const float* w_hh_t, int64_t sequences, int64_t frames, int64_t hidden,
                float* out) {
  for (int64_t first = 0; first < sequences; first += kMaxGroup) {
    switch (std::min(kMaxGroup, sequences - first)) {
      case 1: lstm_group<1>(gates_in, w_hh_t, first, frames, hidden, out); break;
      case 2: lstm_group<2>(gates_in, w_hh_t, first, frames, hidden, out); break;
      case 3: lstm_group<3>(gates_in, w_hh_t, first, frames, hidden, out); break;
      default: lstm_group<kMaxGroup>(gates_in, w_hh_t, first, frames, hidden, out); break;
    }
  }
}

}  // namespace troupe::dbn::kernel
