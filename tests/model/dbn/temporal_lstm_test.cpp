// The inference LSTM (lstm_kernel.h) against libtorch's LSTM, and the vector math it and the
// attention kernel are built on against libm.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "model/dbn/temporal_lstm.h"
#include "model/dbn/vector_math.h"

namespace troupe::dbn {
namespace {

TEST(VectorMath, ExpSigmoidAndTanhMatchLibm) {
  double worst_exp = 0.0, worst_sigmoid = 0.0, worst_tanh = 0.0;
  for (double x = -100.0; x <= 100.0; x += 0.0137) {
    const auto xf = static_cast<float>(x);
    if (xf <= 0.0f) {
      const double exact = std::exp(static_cast<double>(xf));
      if (exact > 1e-30) worst_exp = std::max(worst_exp, std::abs(kernel::exp_nonpositive(xf) - exact) / exact);
    }
    worst_sigmoid =
        std::max(worst_sigmoid, std::abs(kernel::sigmoid(xf) - 1.0 / (1.0 + std::exp(-static_cast<double>(xf)))));
    worst_tanh = std::max(worst_tanh, std::abs(kernel::tanh(xf) - std::tanh(static_cast<double>(xf))));
  }
  EXPECT_LT(worst_exp, 5e-7);
  EXPECT_LT(worst_sigmoid, 2e-7);
  EXPECT_LT(worst_tanh, 3e-7);
  EXPECT_EQ(kernel::exp_nonpositive(0.0f), 1.0f);
  EXPECT_EQ(kernel::exp_nonpositive(-1000.0f) < 1e-37f, true);
  EXPECT_EQ(kernel::tanh(0.0f), 0.0f);
}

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
