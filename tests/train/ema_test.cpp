#include "train/ema.h"

#include <gtest/gtest.h>

namespace troupe::train {
namespace {

TEST(Ema, AveragesWeightsAndCopiesThemBack) {
  torch::nn::Linear model(2, 1);
  torch::NoGradGuard no_grad;
  model->weight.fill_(1.0);
  model->bias.fill_(0.0);
  Ema ema(*model, 0.9);
  model->weight.fill_(3.0);
  model->bias.fill_(1.0);
  ema.update(*model);  // 0.9 * 1 + 0.1 * 3 = 1.2; 0.9 * 0 + 0.1 * 1 = 0.1
  ema.update(*model);  // 0.9 * 1.2 + 0.1 * 3 = 1.38; 0.9 * 0.1 + 0.1 = 0.19
  torch::nn::Linear averaged(2, 1);
  ema.copy_to(*averaged);
  EXPECT_TRUE(torch::allclose(averaged->weight, torch::full({1, 2}, 1.38f)));
  EXPECT_TRUE(torch::allclose(averaged->bias, torch::full({1}, 0.19f)));
  EXPECT_FLOAT_EQ(model->weight[0][0].item<float>(), 3.0f) << "the live model is untouched";
}

}  // namespace
}  // namespace troupe::train
