#include "model/dbn/floor_limits.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.h"

namespace troupe::dbn {
namespace {

constexpr int kSpacingPasses = 50;

using Frame = torch::TensorAccessor<double, 2>;  // (C, 2): every root at one time

// Shortens each root's step from `before` to `now` to at most max_speed / fps.
void limit_speed(const Frame& before, Frame now, const FloorLimits& limits) {
  const double max_step = limits.max_speed / limits.fps;
  for (int64_t d = 0; d < now.size(0); ++d) {
    const double dx = now[d][0] - before[d][0], dy = now[d][1] - before[d][1];
    const double step = std::hypot(dx, dy);
    if (step <= max_step) continue;
    now[d][0] = before[d][0] + dx * max_step / step;
    now[d][1] = before[d][1] + dy * max_step / step;
  }
}

// The unit vector from root a to root b of `roots`; for coincident roots, a fixed direction
// that differs per pair.
std::array<double, 2> direction(const Frame& roots, int64_t a, int64_t b) {
  const double dx = roots[b][0] - roots[a][0], dy = roots[b][1] - roots[a][1];
  const double distance = std::hypot(dx, dy);
  if (distance < 1e-9) {
    const double angle = static_cast<double>(a * 7 + b);
    return {std::cos(angle), std::sin(angle)};
  }
  return {dx / distance, dy / distance};
}

// One pass over all pairs; true if some pair was too close. A pair is pushed apart along the
// line that joined it in the frame before (if any): dancers who meet stay on their own sides
// instead of swapping them in one frame.
bool push_apart(const Frame* before, Frame roots, double min_distance) {
  bool moved = false;
  for (int64_t a = 0; a < roots.size(0); ++a) {
    for (int64_t b = a + 1; b < roots.size(0); ++b) {
      const double distance = std::hypot(roots[b][0] - roots[a][0], roots[b][1] - roots[a][1]);
      if (distance >= min_distance) continue;
      const auto [ux, uy] = direction(before != nullptr ? *before : roots, a, b);
      // Where the pair would be along u, min_distance apart about its midpoint; a hair beyond
      // so that what later pairs move leaves this pair at min_distance, not under it.
      const double mx = 0.5 * (roots[a][0] + roots[b][0]), my = 0.5 * (roots[a][1] + roots[b][1]);
      const double half = 0.5 * min_distance * (1.0 + 1e-6);
      roots[a][0] = mx - ux * half, roots[a][1] = my - uy * half;
      roots[b][0] = mx + ux * half, roots[b][1] = my + uy * half;
      moved = true;
    }
  }
  return moved;
}

void keep_inside(Frame roots, const FloorArea& area) {
  for (int64_t d = 0; d < roots.size(0); ++d) {
    roots[d][0] = std::clamp(roots[d][0], area.x_min, area.x_max);
    roots[d][1] = std::clamp(roots[d][1], area.y_min, area.y_max);
  }
}

// Spacing and area together: the area's edge can bring a pushed pair back too close.
void space_out(const Frame* before, Frame roots, const FloorLimits& limits) {
  keep_inside(roots, limits.area);
  for (int pass = 0; pass < kSpacingPasses && push_apart(before, roots, limits.min_distance); ++pass) {
    keep_inside(roots, limits.area);
  }
}

}  // namespace

torch::Tensor keep_within_limits(const torch::Tensor& paths, int64_t fixed, const FloorLimits& limits) {
  if (paths.dim() != 4 || paths.size(-1) != 2 || fixed < 0 || fixed > paths.size(2)) {
    throw Error("floor limits need paths (batch, dancers, frames, 2) and 0 <= fixed frames <= frames");
  }
  auto out = paths.to(torch::kCPU, torch::kFloat64).permute({0, 2, 1, 3}).contiguous();  // (B, T, C, 2)
  auto o = out.accessor<double, 4>();
  for (int64_t b = 0; b < out.size(0); ++b) {
    for (int64_t t = fixed; t < out.size(1); ++t) {
      const Frame before = o[b][std::max<int64_t>(t - 1, 0)];
      if (t >= 1) limit_speed(before, o[b][t], limits);
      space_out(t >= 1 ? &before : nullptr, o[b][t], limits);
    }
  }
  return out.permute({0, 2, 1, 3}).contiguous().to(paths.options());
}

}  // namespace troupe::dbn
