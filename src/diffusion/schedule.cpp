#include "diffusion/schedule.h"

#include <cmath>

#include "core/error.h"

namespace troupe::diffusion {

NoiseSchedule NoiseSchedule::cosine(int64_t steps) {
  constexpr double s = 0.008;
  const auto f = [&](double t) {
    const double c = std::cos((t / steps + s) / (1 + s) * M_PI / 2);
    return c * c;
  };
  std::vector<float> alphas(steps);
  for (int64_t i = 0; i < steps; ++i) {
    const double beta = std::min(std::max(1.0 - f(i + 1) / f(i), 0.0), 0.999);
    alphas[i] = static_cast<float>(1.0 - static_cast<float>(beta));
  }
  return {torch::tensor(alphas, torch::kFloat32).cumprod(0).to(torch::kFloat64)};
}

torch::Tensor NoiseSchedule::abar(const torch::Tensor& t) const {
  const auto padded = torch::cat({torch::ones({1}, torch::kFloat64), alphas_cumprod});  // index 0 <-> t = -1
  return padded.index({(t.to(torch::kLong) + 1).cpu()});
}

std::vector<std::pair<int64_t, int64_t>> ddim_time_pairs(int64_t steps, int64_t sampling_steps) {
  if (sampling_steps < 1 || sampling_steps > steps)
    throw Error("sampling steps must be between 1 and " + std::to_string(steps) + ", got " +
                std::to_string(sampling_steps));
  // linspace(-1, steps-1, sampling_steps+1), truncated to integers, reversed.
  std::vector<int64_t> times(sampling_steps + 1);
  for (int64_t i = 0; i <= sampling_steps; ++i)
    times[i] = static_cast<int64_t>(-1.0 + static_cast<double>(steps) * i / sampling_steps);
  std::vector<std::pair<int64_t, int64_t>> pairs;
  for (int64_t i = sampling_steps; i > 0; --i) pairs.emplace_back(times[i], times[i - 1]);
  return pairs;
}

}  // namespace troupe::diffusion
