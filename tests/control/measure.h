#pragma once
// Invariants measured on planned trajectories, shared by the planner and plan tests.
#include <algorithm>
#include <cmath>
#include <limits>

#include "control/path_planner.h"

namespace troupe::control {

struct Closest {
  double distance = std::numeric_limits<double>::infinity();
  int frame = -1, a = -1, b = -1;
};

inline Closest closest_pair(const Trajectories& tr) {
  Closest best;
  for (int t = 0; t < tr.frames; ++t) {
    for (int a = 0; a < tr.dancers; ++a) {
      for (int b = a + 1; b < tr.dancers; ++b) {
        const double d = distance(tr.at(a, t), tr.at(b, t));
        if (d < best.distance) best = {d, t, a, b};
      }
    }
  }
  return best;
}

// The fastest frame-to-frame speed of any dancer, m/s.
inline double top_speed(const Trajectories& tr, double fps) {
  double top = 0;
  for (int d = 0; d < tr.dancers; ++d) {
    for (int t = 1; t < tr.frames; ++t) top = std::max(top, distance(tr.at(d, t), tr.at(d, t - 1)) * fps);
  }
  return top;
}

// The largest frame-to-frame change of velocity, m/s^2: small means no velocity jumps anywhere.
inline double top_acceleration(const Trajectories& tr, double fps) {
  double top = 0;
  for (int d = 0; d < tr.dancers; ++d) {
    for (int t = 1; t + 1 < tr.frames; ++t) {
      const Point p = tr.at(d, t - 1), q = tr.at(d, t), r = tr.at(d, t + 1);
      top = std::max(top, std::hypot(r.x - 2 * q.x + p.x, r.y - 2 * q.y + p.y) * fps * fps);
    }
  }
  return top;
}

inline bool on_stage(const Trajectories& tr, const PlannerOptions& o) {
  for (const Point& p : tr.xy) {
    if (std::abs(p.x) > o.stage_half_width + 1e-9 || std::abs(p.y) > o.stage_half_depth + 1e-9) return false;
  }
  return true;
}

}  // namespace troupe::control
