// The counter-based dropout: drop rate, scaling, independence, determinism, gradients.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "core/error.h"
#include "model/common/dropout.h"

namespace troupe::model {
namespace {

TEST(Dropout, DropsAFractionPAndScalesTheRest) {
  const auto x = torch::full({1000, 1000}, 3.0f);
  for (double p : {0.1, 0.25, 0.5}) {
    const auto mask = dropout_mask(x, p, 12345);
    const auto dropped = (mask == 0).to(torch::kDouble).mean().item<double>();
    const double sigma = std::sqrt(p * (1 - p) / 1e6);
    EXPECT_NEAR(dropped, p, 5 * sigma) << "p " << p;
    const auto kept = mask.masked_select(mask != 0);
    EXPECT_TRUE(torch::all(kept == static_cast<float>(1.0 / (1.0 - p))).item<bool>());
  }
}

// Neighbouring elements (and elements a row apart) are dropped independently: both dropped
// with probability p^2.
TEST(Dropout, NeighboursAreIndependent) {
  const double p = 0.3;
  const auto dropped = (dropout_mask(torch::zeros({1000, 1000}), p, 7) == 0).to(torch::kDouble);
  const double sigma = std::sqrt(p * p * (1 - p * p) / 1e6);
  const auto next = (dropped.narrow(1, 0, 999) * dropped.narrow(1, 1, 999)).mean().item<double>();
  const auto below = (dropped.narrow(0, 0, 999) * dropped.narrow(0, 1, 999)).mean().item<double>();
  EXPECT_NEAR(next, p * p, 5 * sigma);
  EXPECT_NEAR(below, p * p, 5 * sigma);
}

TEST(Dropout, SeededByTorchAndIndependentOfThreads) {
  Dropout dropout(0.2);
  dropout->train();
  const auto x = torch::randn({300, 500});
  torch::manual_seed(3);
  const auto first = dropout(x);
  const auto second = dropout(x);
  EXPECT_FALSE(torch::equal(first, second)) << "each call draws a new mask";
  const int threads = torch::get_num_threads();
  torch::set_num_threads(1);
  torch::manual_seed(3);
  const auto one_thread = dropout(x);
  torch::set_num_threads(threads);
  EXPECT_TRUE(torch::equal(first, one_thread));
}

TEST(Dropout, IsTheIdentityInEvalModeAndDifferentiableInTraining) {
  Dropout dropout(0.5);
  const auto x = torch::randn({64, 64}).requires_grad_();
  dropout->eval();
  EXPECT_TRUE(dropout(x).is_same(x));
  dropout->train();
  const auto y = dropout(x);
  const auto grad = torch::autograd::grad({y.sum()}, {x})[0];
  // dy/dx is the mask: y = x * mask exactly.
  EXPECT_TRUE(torch::allclose(y, x * grad));
  EXPECT_TRUE(torch::all((grad == 0) | (grad == 2.0f)).item<bool>());
}

// The float32 path multiplies without a mask tensor and regenerates the mask for the gradient:
// the same numbers as x * mask, for a non-contiguous x too.
TEST(Dropout, AppliedWithoutAMaskTensorGivesXTimesTheMask) {
  const auto x = torch::randn({70, 90}).t().requires_grad_();
  const auto mask = dropout_mask(x.detach().contiguous(), 0.3, 99);
  const auto y = apply_dropout(x, 0.3, 99);
  EXPECT_TRUE(torch::equal(y, x.detach() * mask));
  const auto w = torch::randn({90, 70});
  const auto grad = torch::autograd::grad({(y * w).sum()}, {x})[0];
  EXPECT_TRUE(torch::equal(grad, w * mask));
  const auto y16 = apply_dropout(x.detach().to(torch::kBFloat16), 0.3, 99);  // the mask path
  EXPECT_TRUE(torch::equal(y16, x.detach().to(torch::kBFloat16) * mask.to(torch::kBFloat16)));
}

TEST(Dropout, ProbabilityOutsideZeroToOneIsAnError) {
  EXPECT_THROW(Dropout(1.0), Error);
  EXPECT_THROW(Dropout(-0.1), Error);
  EXPECT_NO_THROW(Dropout(0.0));
}

}  // namespace
}  // namespace troupe::model
