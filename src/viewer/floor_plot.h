#pragma once
// `troupe render --png`: a top-down plot of every dancer's floor path (the root's x-y), with start
// (disc) and end (square) markers, a metre grid with labels and a colour legend, for reports.
#include <vector>

#include "viewer/image.h"
#include "viewer/viewer_page.h"

namespace troupe::viewer {

struct FloorPoint {
  double x = 0, y = 0;  // metres on Troupe's floor plane
};
using FloorPath = std::vector<FloorPoint>;

// Each dancer's root (joint 0) on the floor, frame by frame.
std::vector<FloorPath> floor_paths(const ViewerScene& scene);

// Where floor points land in a square plot of `size` pixels: x to the right, y up, equal scale,
// the paths' bounds plus a margin centred in the area right of and above the axis labels.
class PlotLayout {
 public:
  PlotLayout(const std::vector<FloorPath>& paths, int size);
  double pixel_x(double x) const;
  double pixel_y(double y) const;
  int size() const { return size_; }
  int label_margin() const { return label_margin_; }
  double grid_step() const { return grid_step_; }
  // The floor area the plot shows, metres.
  double min_x() const { return min_x_; }
  double min_y() const { return min_y_; }
  double span() const { return span_; }

 private:
  int size_, label_margin_;
  double min_x_ = 0, min_y_ = 0, span_ = 1, pixels_per_metre_ = 1, grid_step_ = 1;
};

RgbImage render_floor_plot(const std::vector<FloorPath>& paths, int size = 800);

}  // namespace troupe::viewer
