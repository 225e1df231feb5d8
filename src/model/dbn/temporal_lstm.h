#pragma once
// The Trajectory Encoder's temporal LSTM (batch-first, no dropout between layers), run through
// libtorch when gradients are needed or off the CPU, and through lstm_kernel.h otherwise. Both
// give the same hidden states to float rounding.
#include <torch/torch.h>

namespace troupe::dbn {

// paths (S, T, in) -> every step's last-layer hidden state (S, T, H).
torch::Tensor run_temporal_lstm(torch::nn::LSTM& lstm, const torch::Tensor& paths);

}  // namespace troupe::dbn
