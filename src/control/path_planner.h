#pragma once
// Collision-free floor paths for a group: dancers hold formations at keyframes, move between them
// on smooth minimum-jerk paths and exchange places on curved paths, never closer than a minimum
// distance, inside the stage and under a top speed. Every plan that cannot meet these guarantees
// is refused with a troupe::Error naming the keyframe or swap and the dancers involved.
#include <vector>

#include "control/formation.h"

namespace troupe::control {

// Dancers stand at `positions` at `time` (s). They start moving `transition` s before it; -1 means
// as soon as the previous keyframe is reached. The first keyframe is held from the start.
struct Keyframe {
  double time = 0;
  Formation positions;
  double transition = -1;
};

// Dancers a and b exchange places between start and end (s) while the others hold. A swap must
// fall between transitions: it may not overlap the window in which the group moves to a keyframe.
struct SwapEvent {
  int a = 0, b = 0;
  double start = 0, end = 0;
};

struct PlannerOptions {
  double fps = 30;
  double min_distance = 0.5;                          // between any two roots, at every frame
  double stage_half_width = 6, stage_half_depth = 4;  // |x| and |y| limits, metres
  double max_speed = 2.5;                             // m/s
};

// Per-dancer root positions at every frame: xy[d * frames + t].
struct Trajectories {
  int dancers = 0, frames = 0;
  std::vector<Point> xy;
  const Point& at(int d, int t) const { return xy[static_cast<size_t>(d) * frames + t]; }
};

// Plans `frames` frames of paths through `keys` (in time order) and `swaps` (any order).
Trajectories plan_paths(const std::vector<Keyframe>& keys, const std::vector<SwapEvent>& swaps, int frames,
                        const PlannerOptions& options);

}  // namespace troupe::control
