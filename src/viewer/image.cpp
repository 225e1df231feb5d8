#include "viewer/image.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace troupe::viewer {

namespace {

constexpr int kGlyphWidth = 3;
constexpr int kGlyphHeight = 5;

// Rows of a 3x5 glyph, top first, the high bit of each 3-bit row is the left pixel.
const uint8_t* glyph(char ch) {
  static constexpr uint8_t kDigits[10][kGlyphHeight] = {
      {7, 5, 5, 5, 7}, {2, 6, 2, 2, 7}, {7, 1, 7, 4, 7}, {7, 1, 7, 1, 7}, {5, 5, 7, 1, 1},
      {7, 4, 7, 1, 7}, {7, 4, 7, 5, 7}, {7, 1, 2, 2, 2}, {7, 5, 7, 5, 7}, {7, 5, 7, 1, 7},
  };
  static constexpr uint8_t kMinus[kGlyphHeight] = {0, 0, 7, 0, 0};
  static constexpr uint8_t kDot[kGlyphHeight] = {0, 0, 0, 0, 2};
  static constexpr uint8_t kMetre[kGlyphHeight] = {0, 0, 7, 7, 5};
  if (ch >= '0' && ch <= '9') return kDigits[ch - '0'];
  if (ch == '-') return kMinus;
  if (ch == '.') return kDot;
  if (ch == 'm') return kMetre;
  return nullptr;
}

}  // namespace

RgbImage::RgbImage(int w, int h, const Rgb& background) : width(w), height(h), pixels(size_t(w) * h * 3) {
  for (size_t i = 0; i < pixels.size(); i += 3) std::memcpy(&pixels[i], background.data(), 3);
}

Rgb RgbImage::at(int x, int y) const {
  const uint8_t* p = &pixels[(size_t(y) * width + x) * 3];
  return {p[0], p[1], p[2]};
}

void RgbImage::set(int x, int y, const Rgb& color) {
  if (x < 0 || y < 0 || x >= width || y >= height) return;
  std::memcpy(&pixels[(size_t(y) * width + x) * 3], color.data(), 3);
}

void RgbImage::fill_rect(int x0, int y0, int x1, int y1, const Rgb& color) {
  for (int y = std::max(y0, 0); y <= std::min(y1, height - 1); ++y)
    for (int x = std::max(x0, 0); x <= std::min(x1, width - 1); ++x) set(x, y, color);
}

void RgbImage::fill_disc(double cx, double cy, double radius, const Rgb& color) {
  const int x0 = static_cast<int>(std::floor(cx - radius)), x1 = static_cast<int>(std::ceil(cx + radius));
  const int y0 = static_cast<int>(std::floor(cy - radius)), y1 = static_cast<int>(std::ceil(cy + radius));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const double dx = x + 0.5 - cx, dy = y + 0.5 - cy;  // pixel centres
      if (dx * dx + dy * dy <= radius * radius) set(x, y, color);
    }
}

void RgbImage::draw_line(double x0, double y0, double x1, double y1, double w, const Rgb& color) {
  // Stamping discs every half pixel is simple and gives round joints between path segments.
  const double length = std::hypot(x1 - x0, y1 - y0);
  const int steps = std::max(1, static_cast<int>(std::ceil(length * 2)));
  for (int i = 0; i <= steps; ++i) {
    const double f = double(i) / steps;
    fill_disc(x0 + f * (x1 - x0), y0 + f * (y1 - y0), w / 2, color);
  }
}

void RgbImage::draw_text(int x, int y, const char* text, int scale, const Rgb& color) {
  for (const char* ch = text; *ch; ++ch, x += (kGlyphWidth + 1) * scale) {
    const uint8_t* rows = glyph(*ch);
    if (!rows) continue;
    for (int row = 0; row < kGlyphHeight; ++row)
      for (int col = 0; col < kGlyphWidth; ++col)
        if (rows[row] & (4 >> col))
          fill_rect(x + col * scale, y + row * scale, x + (col + 1) * scale - 1, y + (row + 1) * scale - 1, color);
  }
}

int text_width(const char* text, int scale) {
  const int n = static_cast<int>(std::strlen(text));
  return n == 0 ? 0 : (n * (kGlyphWidth + 1) - 1) * scale;
}

}  // namespace troupe::viewer
