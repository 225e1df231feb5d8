#pragma once
// A plain 8-bit RGB raster and the few drawing operations the floor plot needs.
#include <cstdint>
#include <vector>

#include "viewer/palette.h"

namespace troupe::viewer {

struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> pixels;  // rows top to bottom, 3 bytes per pixel

  RgbImage(int width, int height, const Rgb& background);
  Rgb at(int x, int y) const;
  void set(int x, int y, const Rgb& color);  // ignores pixels outside the image

  void fill_rect(int x0, int y0, int x1, int y1, const Rgb& color);  // inclusive corners
  void fill_disc(double cx, double cy, double radius, const Rgb& color);
  // A round-capped line `width` pixels wide.
  void draw_line(double x0, double y0, double x1, double y1, double width, const Rgb& color);
  // Digits, '-', '.' and 'm' in a 3x5 pixel font scaled by `scale`; (x, y) is the top-left corner.
  void draw_text(int x, int y, const char* text, int scale, const Rgb& color);
};

// Width in pixels of `text` as draw_text draws it.
int text_width(const char* text, int scale);

}  // namespace troupe::viewer
