#include "diffusion/ddim.h"

#include <cmath>

namespace troupe::diffusion {

torch::Tensor ddim_sample(const NoiseSchedule& schedule, const X0Predictor& predict, at::IntArrayRef shape,
                          const DdimOptions& options, const Constraint& constrain,
                          const torch::TensorOptions& tensor_options) {
  const auto apply_constraint = [&](const torch::Tensor& x, int64_t t) { return constrain ? constrain(x, t) : x; };
  auto x = apply_constraint(torch::randn(shape, tensor_options), schedule.steps() - 1);
  const auto abar = schedule.alphas_cumprod.accessor<double, 1>();
  for (const auto& [t, t_next] : ddim_time_pairs(schedule.steps(), options.steps)) {
    const auto x0 = predict(x, t).clamp(-1.0, 1.0);
    if (t_next < 0) {
      x = apply_constraint(x0, -1);
      break;
    }
    const double a = abar[t], a_next = abar[t_next];
    const auto eps = (x / std::sqrt(a) - x0) / std::sqrt(1.0 / a - 1.0);
    const double sigma = options.eta * std::sqrt((1.0 - a / a_next) * (1.0 - a_next) / (1.0 - a));
    const double c = std::sqrt(std::max(0.0, 1.0 - a_next - sigma * sigma));
    x = apply_constraint(std::sqrt(a_next) * x0 + c * eps + sigma * torch::randn_like(x), t_next);
  }
  return x;
}

}  // namespace troupe::diffusion
