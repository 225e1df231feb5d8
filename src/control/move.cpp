#include "control/move.h"

namespace troupe::control {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Progress u in [0, 1] and du/dt of a move at time t.
std::pair<double, double> progress(const Move& m, double t) {
  if (t <= m.start) return {0.0, 0.0};
  if (t >= m.end) return {1.0, 0.0};
  const double duration = m.end - m.start;
  return {(t - m.start) / duration, 1 / duration};
}

// The orbit's half-axis vectors: from the midpoint to `from`, and sideways (scaled by flatness).
std::pair<Point, Point> orbit_axes(const Move& m) {
  const Point half = 0.5 * (m.to - m.from);
  return {-1.0 * half, -m.turn * m.flatness * left_of(half)};
}

}  // namespace

Point position(const Move& m, double t) {
  const double u = progress(m, t).first;
  if (u >= 1) return m.to;
  if (m.orbit) {
    const auto [major, minor] = orbit_axes(m);
    const double angle = kPi * ease(u);
    return 0.5 * (m.from + m.to) + std::cos(angle) * major + std::sin(angle) * minor;
  }
  const Point travel = m.to - m.from;
  const Point side = norm(travel) > 0 ? (1 / norm(travel)) * left_of(travel) : Point{};
  return m.from + ease(u) * travel + m.bump * bump(u) * side;
}

double speed(const Move& m, double t) {
  const auto [u, rate] = progress(m, t);
  if (rate == 0) return 0;
  if (m.orbit) {
    const auto [major, minor] = orbit_axes(m);
    const double angle = kPi * ease(u), angle_rate = kPi * ease_rate(u) * rate;
    return angle_rate * norm(-std::sin(angle) * major + std::cos(angle) * minor);
  }
  const Point travel = m.to - m.from;
  const Point side = norm(travel) > 0 ? (1 / norm(travel)) * left_of(travel) : Point{};
  return rate * norm(ease_rate(u) * travel + m.bump * bump_rate(u) * side);
}

}  // namespace troupe::control
