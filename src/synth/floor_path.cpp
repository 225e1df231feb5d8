#include "synth/floor_path.h"

#include <cmath>
#include <cstdint>

namespace troupe::synth::choreography {

FloorPath read_path(const torch::Tensor& path, const torch::Tensor& facing, double fps) {
  const auto p = path.to(torch::kCPU, torch::kFloat64).contiguous();
  const auto f = facing.to(torch::kCPU, torch::kFloat64).contiguous();
  const auto pa = p.accessor<double, 2>();
  const auto fa = f.accessor<double, 1>();
  FloorPath out;
  out.fps = fps;
  const int64_t n = p.size(0);
  for (int64_t i = 0; i < n; ++i) {
    out.points.push_back({pa[i][0], 0, -pa[i][1]});
    double yaw = fa[i];
    if (i > 0) yaw = out.yaw.back() + std::remainder(yaw - fa[i - 1], 2 * M_PI);
    out.yaw.push_back(yaw);
  }
  for (int64_t i = 0; i < n; ++i) {
    const int64_t a = std::max<int64_t>(i - 1, 0), b = std::min<int64_t>(i + 1, n - 1);
    out.speed.push_back(norm(out.points[b] - out.points[a]) * fps / static_cast<double>(b - a));
  }
  return out;
}

}  // namespace troupe::synth::choreography
