#pragma once
// How the path planner moves one dancer: a minimum-jerk ease from one spot to another (with an
// optional sideways detour), or half an ellipse around a partner's midpoint for a swap. Both
// start and stop at rest, so consecutive moves join without a jolt.
#include <cmath>
#include <utility>

#include "control/formation.h"

namespace troupe::control {

inline Point operator+(Point a, Point b) { return {a.x + b.x, a.y + b.y}; }
inline Point operator-(Point a, Point b) { return {a.x - b.x, a.y - b.y}; }
inline Point operator*(double k, Point a) { return {k * a.x, k * a.y}; }
inline Point left_of(Point a) { return {-a.y, a.x}; }
inline double norm(Point a) { return std::hypot(a.x, a.y); }

// Minimum-jerk progress 10u^3 - 15u^4 + 6u^5: starts and stops with zero velocity and acceleration.
inline double ease(double u) { return u * u * u * (10 + u * (-15 + 6 * u)); }
inline double ease_rate(double u) { return 30 * u * u * (1 - u) * (1 - u); }
// The peak of ease_rate, at u = 1/2.
constexpr double kPeakEaseRate = 1.875;
// A sideways bump 64u^3(1-u)^3: 1 half-way, flat at both ends, so a detour keeps the ease's
// zero velocity at the keyframes.
inline double bump(double u) { return 64 * std::pow(u * (1 - u), 3); }
inline double bump_rate(double u) { return 192 * std::pow(u * (1 - u), 2) * (1 - 2 * u); }

// One dancer's movement over [start, end]: standing at `from` before, at `to` after.
struct Move {
  double start = 0, end = 0;
  Point from, to;
  double bump = 0;      // easing moves: sideways offset half-way (m), positive to the left of travel
  bool orbit = false;   // swaps: half an ellipse around the midpoint of from and to
  double flatness = 1;  // orbits: the ellipse's semi-minor axis over its semi-major axis
  int turn = 1;         // orbits: +1 counter-clockwise, -1 clockwise
};

// Where the dancer is at time t (at `from` before the move, at `to` after it), and how fast it goes.
Point position(const Move& m, double t);
double speed(const Move& m, double t);

}  // namespace troupe::control
