#include "viewer/palette.h"

#include <cstdio>

namespace troupe::viewer {

namespace {
// Blue, orange, green, purple, yellow, sky, tan, pink, olive, teal: neighbours differ in hue and
// brightness, all read on the viewer's dark floor and the plot's white page, and none is red,
// which both reserve for pairs that are too close.
constexpr Rgb kPalette[] = {
    {0x3d, 0x8b, 0xf0}, {0xf0, 0x9a, 0x1f}, {0x2f, 0xb5, 0x7e}, {0xb4, 0x72, 0xd6}, {0xe8, 0xd4, 0x3a},
    {0x6c, 0xcf, 0xf6}, {0xc8, 0x9f, 0x6e}, {0xf2, 0x8c, 0xc0}, {0x9c, 0xa8, 0x3c}, {0x2a, 0xa8, 0xa8},
};
constexpr int kPaletteSize = sizeof(kPalette) / sizeof(kPalette[0]);
}  // namespace

Rgb dancer_color(int dancer) { return kPalette[((dancer % kPaletteSize) + kPaletteSize) % kPaletteSize]; }

std::string css_color(const Rgb& color) {
  char text[8];
  std::snprintf(text, sizeof(text), "#%02x%02x%02x", color[0], color[1], color[2]);
  return text;
}

}  // namespace troupe::viewer
