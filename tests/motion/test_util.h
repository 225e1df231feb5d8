#pragma once
// Helpers shared by the motion tests.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <functional>

namespace troupe::motion::testing {

inline void expect_close(const torch::Tensor& a, const torch::Tensor& b, double tol, const std::string& what = "") {
  ASSERT_EQ(a.sizes(), b.sizes()) << what;
  const double err = (a - b).abs().max().item<double>();
  EXPECT_LE(err, tol) << what << ": max abs error " << err;
}

// Central-difference check of the gradient of sum(f(x) * w) for a fixed random w, in float64:
// an independent check that autograd's gradient is the true derivative.
inline void expect_gradient_matches_finite_differences(const std::function<torch::Tensor(const torch::Tensor&)>& f,
                                                       const torch::Tensor& x0, double tol = 1e-6) {
  auto x = x0.to(torch::kFloat64).clone().requires_grad_(true);
  const auto y = f(x);
  const auto w = torch::randn(y.sizes(), torch::kFloat64);
  const auto analytic = torch::autograd::grad({(y * w).sum()}, {x})[0];
  const double h = 1e-6;
  auto flat = x.detach().clone().reshape(-1);
  auto numeric = torch::zeros_like(flat);
  for (int64_t i = 0; i < flat.numel(); ++i) {
    auto plus = flat.clone(), minus = flat.clone();
    plus[i] += h;
    minus[i] -= h;
    const double fp = (f(plus.reshape(x.sizes())) * w).sum().item<double>();
    const double fm = (f(minus.reshape(x.sizes())) * w).sum().item<double>();
    numeric[i] = (fp - fm) / (2 * h);
  }
  expect_close(analytic.reshape(-1), numeric, tol, "gradient");
}

}  // namespace troupe::motion::testing
