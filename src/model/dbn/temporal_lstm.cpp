#include "model/dbn/temporal_lstm.h"

#include <ATen/Parallel.h>

#include "model/common/ops.h"
#include "model/dbn/lstm_kernel.h"

namespace troupe::dbn {

namespace {

// One layer: the input projections of all steps in one matrix product, then the recurrence,
// sequences in parallel.
torch::Tensor lstm_layer(const torch::Tensor& input, const torch::Tensor& w_ih, const torch::Tensor& w_hh,
                         const torch::Tensor& b_ih, const torch::Tensor& b_hh) {
  const int64_t sequences = input.size(0), frames = input.size(1), hidden = w_hh.size(1);
  const auto gates_in = torch::addmm(b_ih + b_hh, input.reshape({sequences * frames, input.size(2)}), w_ih.t())
                            .contiguous();  // (S*T, 4H)
  const auto w_hh_t = w_hh.t().contiguous();  // (H, 4H)
  auto out = torch::empty({sequences, frames, hidden}, input.options());
  const float *gates_data = gates_in.data_ptr<float>(), *w_data = w_hh_t.data_ptr<float>();
  float* out_data = out.data_ptr<float>();
  at::parallel_for(0, sequences, 1, [&](int64_t begin, int64_t end) {
    kernel::lstm_layer(gates_data + begin * frames * 4 * hidden, w_data, end - begin, frames, hidden,
                       out_data + begin * frames * hidden);
  });
  return out;
}

}  // namespace

torch::Tensor run_temporal_lstm(torch::nn::LSTM& lstm, const torch::Tensor& paths) {
  if (!ops::lstm_kernel(lstm->options, lstm->is_training(), paths)) return std::get<0>(lstm->forward(paths));
  const auto weights = lstm->all_weights();  // per layer: w_ih, w_hh, b_ih, b_hh
  auto h = paths.contiguous();
  for (size_t layer = 0; layer + 3 < weights.size(); layer += 4) {
    h = lstm_layer(h, weights[layer], weights[layer + 1], weights[layer + 2], weights[layer + 3]);
  }
  return h;
}

}  // namespace troupe::dbn
