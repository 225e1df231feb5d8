#pragma once
// Physical limits on generated floor trajectories (beyond the paper). The DBN is trained
// teacher-forced, and its roll-out feeds on its own output: a small drift grows, unchecked,
// into roots racing round the stage at several metres per second or walking through each
// other. Holding every predicted frame to a top speed and a minimum spacing before it is fed
// back keeps the roll-out among the states it learned from, and the trajectories danceable.
// (No acceleration limit: chasing the prediction under one overshoots, and the roll-out
// then circles round its own targets, docs/dbn.md.)
#include <torch/torch.h>

#include <limits>

namespace troupe::dbn {

// A rectangle of the floor, metres; unbounded by default.
struct FloorArea {
  double x_min = -std::numeric_limits<double>::infinity(), x_max = std::numeric_limits<double>::infinity();
  double y_min = -std::numeric_limits<double>::infinity(), y_max = std::numeric_limits<double>::infinity();
};

// The defaults are Troupe-Synth's extremes: its fastest root moves at 2.6 m/s, and it keeps
// roots 0.5 m apart.
struct FloorLimits {
  double fps = 30.0;
  double max_speed = 2.5;     // m/s
  double min_distance = 0.5;  // m between any two roots
  // Added to min_distance while the DBN rolls out, before its paths are smoothed: smoothing
  // then seldom brings a pair back under min_distance, and the last pass, which would push
  // such pairs apart frame by frame (a jitter), has little left to do.
  double rollout_margin = 0.25;  // m
  // Where roots may go. generate_trajectories narrows it to the DBN's training range: beyond
  // it the normalizer clips, and two roots clipped onto the same edge would collapse together.
  FloorArea area;
};

// Paths (B, C, T, 2) in metres; the first `fixed` frames are kept as they are and every later
// frame is made feasible in turn from the one before it: each root's step is shortened to at
// most max_speed / fps, then pairs closer than min_distance are set min_distance apart about
// their midpoint, along the line that joined them in the frame before (so that they keep their
// sides; coincident roots along a fixed direction by index), and roots outside the area are
// brought back to its edge, until no pair is too close, or 50 passes. Returns a new tensor.
torch::Tensor keep_within_limits(const torch::Tensor& paths, int64_t fixed, const FloorLimits& limits);

}  // namespace troupe::dbn
