#include "train/adan.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

namespace troupe::train {
namespace {

void set_grad(torch::Tensor& p, double g) { p.mutable_grad() = torch::full_like(p, g); }

// float64 parameters take the libtorch-operation path, float32 CPU ones the fused loop.
TEST(Adan, TwoStepsMatchTheFormulaByHand) {
  for (const auto dtype : {torch::kFloat64, torch::kFloat32}) {
    const double tolerance = dtype == torch::kFloat64 ? 1e-12 : 1e-6;
    AdanOptions o;
    o.lr = 0.1;
    auto p = torch::tensor({1.0}, dtype).requires_grad_(true);
    Adan adan({p}, o);
    // Written out with scalars: g1 = 0.5, g2 = -1.5.
    double theta = 1.0, m = 0, v = 0, n = 0, previous = 0;
    const double grads[2] = {0.5, -1.5};
    for (int k = 1; k <= 2; ++k) {
      const double g = grads[k - 1], d = k == 1 ? 0.0 : g - previous;
      m = (1 - o.b1) * m + o.b1 * g;
      v = (1 - o.b2) * v + o.b2 * d;
      n = (1 - o.b3) * n + o.b3 * std::pow(g + (1 - o.b2) * d, 2);
      const double cm = 1 / (1 - std::pow(1 - o.b1, k)), cv = 1 / (1 - std::pow(1 - o.b2, k)),
                   cn = 1 / (1 - std::pow(1 - o.b3, k));
      theta =
          (theta - o.lr * (m * cm + (1 - o.b2) * v * cv) / (std::sqrt(n * cn) + o.eps)) / (1 + o.weight_decay * o.lr);
      previous = g;
      set_grad(p, g);
      adan.step();
      EXPECT_NEAR(p.item<double>(), theta, tolerance) << "step " << k << " " << dtype;
    }
    EXPECT_EQ(adan.steps(), 2);
  }
}

// A non-contiguous parameter takes the libtorch-operation path: both paths give the same steps.
TEST(Adan, FusedLoopAndTensorOperationsAgree) {
  torch::manual_seed(4);
  const auto start = torch::randn({64, 48});
  auto contiguous = start.clone().requires_grad_(true);
  auto strided = start.t().contiguous().t().requires_grad_(true);
  ASSERT_FALSE(strided.is_contiguous());
  AdanOptions o;
  o.lr = 0.01;
  Adan fused({contiguous}, o), reference({strided}, o);
  for (int k = 0; k < 3; ++k) {
    const auto g = torch::randn({64, 48});
    contiguous.mutable_grad() = g.clone();
    strided.mutable_grad() = g.t().contiguous().t();
    fused.step();
    reference.step();
  }
  EXPECT_LT((contiguous - strided).abs().max().item<float>(), 1e-6);
  EXPECT_GT((contiguous - start).abs().max().item<float>(), 1e-3) << "the steps moved the parameter";
}

TEST(Adan, WithoutGradientOnlyTheDecayActs) {
  AdanOptions o;
  o.lr = 0.5;
  o.weight_decay = 0.1;
  auto p = torch::tensor({2.0}, torch::kFloat64).requires_grad_(true);
  Adan adan({p}, o);
  set_grad(p, 0.0);
  adan.step();
  EXPECT_NEAR(p.item<double>(), 2.0 / 1.05, 1e-12);
}

TEST(Adan, MinimizesAQuadratic) {
  AdanOptions o;
  o.lr = 0.05;
  o.weight_decay = 0.0;
  auto x = torch::zeros({4}, torch::kFloat64).requires_grad_(true);
  const auto target = torch::tensor({3.0, -1.0, 0.5, 2.0}, torch::kFloat64);
  Adan adan({x}, o);
  for (int i = 0; i < 1500; ++i) {
    adan.zero_grad();
    (x - target).square().sum().backward();
    adan.step();
  }
  EXPECT_LT((x - target).abs().max().item<double>(), 1e-2);
}

TEST(Adan, SavedStateResumesTheSameTrajectory) {
  const auto run_steps = [](Adan& adan, torch::Tensor& x, int steps) {
    for (int i = 0; i < steps; ++i) {
      adan.zero_grad();
      (x.square() * torch::arange(1, 4, torch::kFloat64)).sum().backward();
      adan.step();
    }
  };
  auto a = torch::tensor({1.0, -2.0, 0.5}, torch::kFloat64).requires_grad_(true);
  Adan adan_a({a}, AdanOptions{});
  run_steps(adan_a, a, 3);
  torch::serialize::OutputArchive out;
  adan_a.save(out);
  std::stringstream buffer;
  out.save_to(buffer);

  auto b = a.detach().clone().requires_grad_(true);
  Adan adan_b({b}, AdanOptions{});
  torch::serialize::InputArchive in;
  in.load_from(buffer);
  adan_b.load(in);
  EXPECT_EQ(adan_b.steps(), 3);
  run_steps(adan_a, a, 2);
  run_steps(adan_b, b, 2);
  EXPECT_TRUE(torch::equal(a, b));
}

}  // namespace
}  // namespace troupe::train
