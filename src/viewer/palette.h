#pragma once
// Per-dancer colours, shared by the viewer page and the floor plot so dancer 3 is the same colour
// in both.
#include <array>
#include <cstdint>
#include <string>

namespace troupe::viewer {

using Rgb = std::array<uint8_t, 3>;

// Ten distinct colours; dancers past the tenth reuse them from the start.
Rgb dancer_color(int dancer);
// "#rrggbb", as CSS and three.js take it.
std::string css_color(const Rgb& color);

}  // namespace troupe::viewer
