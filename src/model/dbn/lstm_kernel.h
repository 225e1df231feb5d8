#pragma once
// The recurrence of one LSTM layer on plain float arrays, for inference (no autograd). At the
// DBN's generation sizes (C sequences of hidden 64), libtorch's LSTM spends its time in the
// dozen operator calls of every step, not in arithmetic; this loop does only the arithmetic
// (docs/dbn_speed.md, "The kernels"). Torch-free, built like the attention kernel
// (model/common/vector_math.h).
#include <cstdint>

namespace troupe::dbn::kernel {

// gates_in (S, T, 4H): x_t W_ih^T + b_ih + b_hh for every step, gate order i, f, g, o
// (PyTorch's); w_hh_t (H, 4H): W_hh transposed. Writes h_t to out (S, T, H); h and c start at 0.
void lstm_layer(const float* gates_in, const float* w_hh_t, int64_t sequences, int64_t frames, int64_t hidden,
                float* out);

}  // namespace troupe::dbn::kernel
