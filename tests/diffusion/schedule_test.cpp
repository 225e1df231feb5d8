#include "diffusion/schedule.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "diffusion/ddim.h"

namespace troupe::diffusion {
namespace {

TEST(Schedule, CosineValuesMatchTheReference) {
  // abar values of the reference implementation (tcdiff_reference.md §3.3).
  const auto s = NoiseSchedule::cosine(1000);
  ASSERT_EQ(s.steps(), 1000);
  const auto abar = s.alphas_cumprod;
  EXPECT_NEAR(abar[0].item<double>(), 0.99996, 5e-6);
  EXPECT_NEAR(abar[19].item<double>(), 0.99825, 5e-6);
  EXPECT_NEAR(abar[499].item<double>(), 0.494, 5e-4);
  EXPECT_NEAR(abar[979].item<double>(), 9.7e-4, 5e-6);
  EXPECT_NEAR(abar[999].item<double>(), 2.4e-9, 1e-9);
  EXPECT_TRUE((abar.diff() < 0).all().item<bool>()) << "signal decreases monotonically";
  EXPECT_EQ(s.abar(torch::tensor({-1})).item<double>(), 1.0);
}

using TimePair = std::pair<int64_t, int64_t>;

TEST(Schedule, DdimTimePairsOfTheReferenceSampler) {
  const auto pairs = ddim_time_pairs(1000, 50);
  ASSERT_EQ(pairs.size(), 50u);
  EXPECT_EQ(pairs.front(), TimePair(999, 979));
  EXPECT_EQ(pairs[1], TimePair(979, 959));
  EXPECT_EQ(pairs.back(), TimePair(19, -1));
  const auto all = ddim_time_pairs(1000, 1000);
  EXPECT_EQ(all.front(), TimePair(999, 998));
  EXPECT_EQ(all.back(), TimePair(0, -1));
  EXPECT_THROW(ddim_time_pairs(1000, 0), Error);
  EXPECT_THROW(ddim_time_pairs(100, 101), Error);
}

// Toy problem with a known optimal denoiser: x0 ~ N(mu, s^2), so
// E[x0 | x_t] = mu + sqrt(a) s^2 / (a s^2 + 1 - a) (x_t - sqrt(a) mu).
struct GaussianToy {
  double mu = 0.3, s = 0.2;
  torch::Tensor x0_given(const torch::Tensor& x_t, double a) const {
    return mu + std::sqrt(a) * s * s / (a * s * s + 1 - a) * (x_t - std::sqrt(a) * mu);
  }
};

// DDPM ancestral sampling written from the posterior q(x_{t-1} | x_t, x0), independently of
// the DDIM code.
torch::Tensor ddpm_sample(const NoiseSchedule& schedule, const GaussianToy& toy, int64_t n) {
  const auto abar = schedule.alphas_cumprod.accessor<double, 1>();
  auto x = torch::randn({n}, torch::kFloat64);
  for (int64_t t = schedule.steps() - 1; t >= 0; --t) {
    const double a = abar[t], a_prev = t > 0 ? abar[t - 1] : 1.0;
    const double beta = 1 - a / a_prev;
    const auto x0 = toy.x0_given(x, a).clamp(-1, 1);
    const auto mean = std::sqrt(a_prev) * beta / (1 - a) * x0 + std::sqrt(1 - beta) * (1 - a_prev) / (1 - a) * x;
    const double variance = beta * (1 - a_prev) / (1 - a);
    x = t > 0 ? mean + std::sqrt(variance) * torch::randn_like(x) : x0;
  }
  return x;
}

TEST(Ddim, AllStepsWithEtaOneMatchesDdpmStatistics) {
  torch::manual_seed(4);
  const auto schedule = NoiseSchedule::cosine(1000);
  const GaussianToy toy;
  const int64_t n = 20000;
  const auto ddim = ddim_sample(
      schedule, [&](const torch::Tensor& x, int64_t t) { return toy.x0_given(x, schedule.alphas_cumprod[t].item<double>()); },
      {n}, DdimOptions{1000, 1.0}, nullptr, torch::kFloat64);
  const auto ddpm = ddpm_sample(schedule, toy, n);
  // Standard error of the mean is s / sqrt(n) = 0.0014.
  EXPECT_NEAR(ddim.mean().item<double>(), toy.mu, 0.006);
  EXPECT_NEAR(ddim.std().item<double>(), toy.s, 0.006);
  EXPECT_NEAR(ddim.mean().item<double>(), ddpm.mean().item<double>(), 0.008);
  EXPECT_NEAR(ddim.std().item<double>(), ddpm.std().item<double>(), 0.008);
}

TEST(Ddim, EtaZeroIsDeterministicGivenTheStartingNoise) {
  const auto schedule = NoiseSchedule::cosine(1000);
  const GaussianToy toy;
  const auto predict = [&](const torch::Tensor& x, int64_t t) {
    return toy.x0_given(x, schedule.alphas_cumprod[t].item<double>());
  };
  torch::manual_seed(5);
  const auto a = ddim_sample(schedule, predict, {1000}, DdimOptions{50, 0.0}, nullptr, torch::kFloat64);
  torch::manual_seed(5);
  const auto b = ddim_sample(schedule, predict, {1000}, DdimOptions{50, 0.0}, nullptr, torch::kFloat64);
  EXPECT_TRUE(torch::equal(a, b));
  EXPECT_NEAR(a.mean().item<double>(), toy.mu, 0.02);
}

}  // namespace
}  // namespace troupe::diffusion
