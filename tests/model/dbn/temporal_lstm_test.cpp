// The inference LSTM (lstm_kernel.h) against libtorch's LSTM.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "model/dbn/temporal_lstm.h"

namespace troupe::dbn {
namespace {

TEST(TemporalLstm, InferenceMatchesLibtorchsLstm) {
  torch::manual_seed(5);
  for (int64_t layers : {1, 3}) {
    torch::nn::LSTM lstm(torch::nn::LSTMOptions(2, 16).num_layers(layers).batch_first(true));
    const auto paths = torch::randn({7, 23, 2}) * 2.0;
    const auto expected = std::get<0>(lstm->forward(paths)).detach();
    torch::NoGradGuard no_grad;
    const auto fast = run_temporal_lstm(lstm, paths);
    ASSERT_EQ(fast.sizes(), expected.sizes());
    EXPECT_LT((fast - expected).abs().max().item<float>(), 2e-6) << layers << " layers";
  }
}

// The kernel advances up to 4 sequences in lockstep and sums gates 16 at a time: every group
// size, and a gate width (4 * 6 = 24) that is not a whole number of vectors.
TEST(TemporalLstm, EveryGroupSizeAndGateWidth) {
  torch::manual_seed(6);
  for (int64_t hidden : {6, 16}) {
    torch::nn::LSTM lstm(torch::nn::LSTMOptions(2, hidden).num_layers(2).batch_first(true));
    for (int64_t sequences = 1; sequences <= 9; ++sequences) {
      const auto paths = torch::randn({sequences, 11, 2});
      const auto expected = std::get<0>(lstm->forward(paths)).detach();
      torch::NoGradGuard no_grad;
      const auto fast = run_temporal_lstm(lstm, paths);
      EXPECT_LT((fast - expected).abs().max().item<float>(), 2e-6) << hidden << " hidden, " << sequences;
    }
  }
}

// With gradients wanted it is libtorch's LSTM, so training differentiates through it.
TEST(TemporalLstm, WithGradientsItIsLibtorchsLstm) {
  torch::nn::LSTM lstm(torch::nn::LSTMOptions(2, 8).num_layers(2).batch_first(true));
  const auto paths = torch::randn({3, 5, 2});
  const auto out = run_temporal_lstm(lstm, paths);
  EXPECT_TRUE(out.requires_grad());
  EXPECT_TRUE(torch::equal(out, std::get<0>(lstm->forward(paths))));
}

}  // namespace
}  // namespace troupe::dbn
