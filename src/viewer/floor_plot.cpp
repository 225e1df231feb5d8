#include "viewer/floor_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/error.h"

namespace troupe::viewer {

namespace {

constexpr Rgb kBackground = {255, 255, 255};
constexpr Rgb kGrid = {226, 228, 233};
constexpr Rgb kAxisText = {90, 96, 110};
constexpr Rgb kOutline = {30, 32, 38};
constexpr double kMarginMetres = 0.5;
constexpr int kMaxGridLines = 16;

double nice_grid_step(double span) {
  for (double step : {1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0})
    if (span / step <= kMaxGridLines) return step;
  return std::ceil(span / kMaxGridLines / 100.0) * 100.0;
}

std::string metres_label(double metres) {
  char text[32];
  std::snprintf(text, sizeof(text), "%gm", metres);
  return text;
}

void draw_grid(RgbImage& image, const PlotLayout& layout) {
  const double step = layout.grid_step();
  const int scale = std::max(1, layout.size() / 400);
  const int left = layout.label_margin(), bottom = layout.size() - layout.label_margin();
  for (double x = std::ceil(layout.min_x() / step) * step; x <= layout.min_x() + layout.span(); x += step) {
    const int px = static_cast<int>(std::lround(layout.pixel_x(x)));
    image.fill_rect(px, 0, px, bottom, kGrid);
    const std::string label = metres_label(x);
    const int label_left = px - text_width(label.c_str(), scale) / 2;
    if (label_left + text_width(label.c_str(), scale) < image.width)  // no half-drawn labels at the edge
      image.draw_text(label_left, bottom + 6 * scale, label.c_str(), scale, kAxisText);
  }
  for (double y = std::ceil(layout.min_y() / step) * step; y <= layout.min_y() + layout.span(); y += step) {
    const int py = static_cast<int>(std::lround(layout.pixel_y(y)));
    image.fill_rect(left, py, layout.size() - 1, py, kGrid);
    const std::string label = metres_label(y);
    if (py - 2 * scale >= 0)
      image.draw_text(left - text_width(label.c_str(), scale) - 4 * scale, py - 2 * scale, label.c_str(), scale,
                      kAxisText);
  }
}

void draw_path(RgbImage& image, const PlotLayout& layout, const FloorPath& path, const Rgb& color) {
  const double width = std::max(2.0, layout.size() / 250.0);
  for (size_t i = 1; i < path.size(); ++i)
    image.draw_line(layout.pixel_x(path[i - 1].x), layout.pixel_y(path[i - 1].y), layout.pixel_x(path[i].x),
                    layout.pixel_y(path[i].y), width, color);
}

// Start: a disc; end: a square; both outlined so they stand out where paths cross.
void draw_markers(RgbImage& image, const PlotLayout& layout, const FloorPath& path, const Rgb& color) {
  const double r = std::max(4.0, layout.size() / 110.0);
  const FloorPoint start = path.front(), end = path.back();
  image.fill_disc(layout.pixel_x(start.x), layout.pixel_y(start.y), r + 1.5, kOutline);
  image.fill_disc(layout.pixel_x(start.x), layout.pixel_y(start.y), r, color);
  const int ex = static_cast<int>(std::lround(layout.pixel_x(end.x)));
  const int ey = static_cast<int>(std::lround(layout.pixel_y(end.y)));
  const int half = static_cast<int>(std::lround(r));
  image.fill_rect(ex - half - 2, ey - half - 2, ex + half + 2, ey + half + 2, kOutline);
  image.fill_rect(ex - half, ey - half, ex + half, ey + half, color);
}

// Dancer numbers beside their colour, top left of the plot area.
void draw_legend(RgbImage& image, const PlotLayout& layout, int dancers) {
  const int scale = std::max(2, layout.size() / 300);
  const int row = 9 * scale;
  const int x = layout.label_margin() + 4 * scale;
  for (int c = 0; c < dancers; ++c) {
    const int y = 4 * scale + c * row;
    image.fill_rect(x, y, x + 5 * scale, y + 5 * scale, dancer_color(c));
    image.draw_text(x + 8 * scale, y, std::to_string(c + 1).c_str(), scale, kOutline);
  }
}

}  // namespace

std::vector<FloorPath> floor_paths(const ViewerScene& scene) {
  validate(scene);
  const size_t joints = scene.parents.size();
  std::vector<FloorPath> paths(scene.dancers);
  for (int c = 0; c < scene.dancers; ++c)
    for (int t = 0; t < scene.frames; ++t) {
      const float* root = &scene.joints[((size_t(c) * scene.frames + t) * joints) * 3];
      paths[c].push_back({root[0], root[1]});
    }
  return paths;
}

PlotLayout::PlotLayout(const std::vector<FloorPath>& paths, int size)
    : size_(size), label_margin_(std::max(24, size / 14)) {
  double lo_x = std::numeric_limits<double>::infinity(), lo_y = lo_x, hi_x = -lo_x, hi_y = -lo_x;
  for (const FloorPath& path : paths)
    for (const FloorPoint& p : path) {
      lo_x = std::min(lo_x, p.x), hi_x = std::max(hi_x, p.x);
      lo_y = std::min(lo_y, p.y), hi_y = std::max(hi_y, p.y);
    }
  span_ = std::max({hi_x - lo_x, hi_y - lo_y, 1.0}) + 2 * kMarginMetres;
  min_x_ = (lo_x + hi_x - span_) / 2;
  min_y_ = (lo_y + hi_y - span_) / 2;
  pixels_per_metre_ = (size_ - label_margin_) / span_;
  grid_step_ = nice_grid_step(span_);
}

double PlotLayout::pixel_x(double x) const { return label_margin_ + (x - min_x_) * pixels_per_metre_; }
double PlotLayout::pixel_y(double y) const { return (size_ - label_margin_) - (y - min_y_) * pixels_per_metre_; }

RgbImage render_floor_plot(const std::vector<FloorPath>& paths, int size) {
  if (size < 64 || size > 8192) throw Error("floor plot: size must be 64 to 8192 pixels, not " + std::to_string(size));
  for (const FloorPath& path : paths)
    if (path.empty()) throw Error("floor plot: a dancer has no frames");
  const PlotLayout layout(paths, size);
  RgbImage image(size, size, kBackground);
  draw_grid(image, layout);
  for (size_t c = 0; c < paths.size(); ++c) draw_path(image, layout, paths[c], dancer_color(static_cast<int>(c)));
  for (size_t c = 0; c < paths.size(); ++c) draw_markers(image, layout, paths[c], dancer_color(static_cast<int>(c)));
  draw_legend(image, layout, static_cast<int>(paths.size()));
  return image;
}

}  // namespace troupe::viewer
