#pragma once
// The planner's floor path as the dancer follows it: positions, headings and speeds sampled at any time
// (linear between frames, held past the ends). A Z-up floor point (x, y) becomes (x, 0, -y) in the body's
// Y-up frame, and a Z-up yaw about +z is the same angle about +y, so yaw 0 faces +z here and -y there.
#include <torch/torch.h>

#include <algorithm>
#include <cstddef>
#include <vector>

#include "synth/small_algebra.h"

namespace troupe::synth::choreography {

struct FloorPath {
  std::vector<Vec3> points;  // Y-up floor points
  std::vector<double> yaw;   // unwrapped, so a turn of the path never jumps by 2 pi
  std::vector<double> speed; // m/s
  double fps = 30;

  double frame_of(double seconds) const {
    return std::clamp(seconds * fps, 0.0, static_cast<double>(points.size() - 1));
  }
  Vec3 position_at(double seconds) const {
    const double u = frame_of(seconds);
    const size_t i = std::min(static_cast<size_t>(u), points.size() - 2);
    return lerp(points[i], points[i + 1], u - static_cast<double>(i));
  }
  double yaw_at(double seconds) const {
    const double u = frame_of(seconds);
    const size_t i = std::min(static_cast<size_t>(u), yaw.size() - 2);
    return yaw[i] + (u - static_cast<double>(i)) * (yaw[i + 1] - yaw[i]);
  }
  double mean_speed(double from_seconds, double to_seconds) const {
    const auto first = static_cast<size_t>(frame_of(from_seconds)), last = static_cast<size_t>(frame_of(to_seconds));
    double sum = 0;
    for (size_t i = first; i <= last; ++i) sum += speed[i];
    return sum / static_cast<double>(last - first + 1);
  }
  double max_speed(double from_seconds, double to_seconds) const {
    double fastest = 0;
    for (auto i = static_cast<size_t>(frame_of(from_seconds)); i <= static_cast<size_t>(frame_of(to_seconds)); ++i)
      fastest = std::max(fastest, speed[i]);
    return fastest;
  }
};

// path: (frames, 2) root x, y in Z-up metres; facing: (frames) yaw about +z (synth/choreography.h).
FloorPath read_path(const torch::Tensor& path, const torch::Tensor& facing, double fps);

}  // namespace troupe::synth::choreography
