// The floor plot of `troupe render --png`: a PNG that libpng decodes, of the asked size, white
// where nothing is drawn and in each dancer's colour along its path.
#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <filesystem>

#include "core/error.h"
#include "viewer/floor_plot.h"
#include "viewer/png.h"

namespace troupe::viewer {
namespace {

struct Decoded {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
  Rgb at(int x, int y) const {
    const uint8_t* p = &rgb[(size_t(y) * width + x) * 3];
    return {p[0], p[1], p[2]};
  }
};

// libpng's simplified reader, independent of how encode_png writes.
Decoded decode_png(const std::string& bytes) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  EXPECT_TRUE(png_image_begin_read_from_memory(&image, bytes.data(), bytes.size())) << image.message;
  image.format = PNG_FORMAT_RGB;
  Decoded out{static_cast<int>(image.width), static_cast<int>(image.height),
              std::vector<uint8_t>(PNG_IMAGE_SIZE(image))};
  EXPECT_TRUE(png_image_finish_read(&image, nullptr, out.rgb.data(), 0, nullptr)) << image.message;
  return out;
}

// Two dancers: one along a diagonal, one around a circle of radius 2 m centred on (3, 1).
std::vector<FloorPath> two_paths() {
  std::vector<FloorPath> paths(2);
  for (int t = 0; t <= 60; ++t) {
    paths[0].push_back({-2.0 + t * 0.05, -1.0 + t * 0.05});
    const double a = 2 * M_PI * t / 60.0;
    paths[1].push_back({3.0 + 2.0 * std::cos(a), 1.0 + 2.0 * std::sin(a)});
  }
  return paths;
}

int pixels_of_color(const Decoded& image, const Rgb& color) {
  int n = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) n += image.at(x, y) == color;
  return n;
}

TEST(FloorPlot, PngDecodesWithTheRequestedSize) {
  const Decoded image = decode_png(encode_png(render_floor_plot(two_paths(), 640)));
  EXPECT_EQ(image.width, 640);
  EXPECT_EQ(image.height, 640);
}

TEST(FloorPlot, PathsAreDrawnInTheirDancersColoursOnAWhiteBackground) {
  const auto paths = two_paths();
  const int size = 600;
  const Decoded image = decode_png(encode_png(render_floor_plot(paths, size)));
  const PlotLayout layout(paths, size);
  // Midway along each path, away from the start and end markers.
  for (int c = 0; c < 2; ++c) {
    const FloorPoint p = paths[c][20];
    const Rgb seen = image.at(static_cast<int>(layout.pixel_x(p.x)), static_cast<int>(layout.pixel_y(p.y)));
    EXPECT_EQ(seen, dancer_color(c)) << "dancer " << c;
    EXPECT_GT(pixels_of_color(image, dancer_color(c)), 200) << "dancer " << c;
  }
  // The far top-right corner holds nothing but the page.
  EXPECT_EQ(image.at(size - 3, 2), (Rgb{255, 255, 255}));
  // The second path is a circle: its centre stays clear of it.
  EXPECT_NE(image.at(static_cast<int>(layout.pixel_x(3.0)), static_cast<int>(layout.pixel_y(1.0))), dancer_color(1));
}

TEST(FloorPlot, LayoutKeepsMetresSquareAndYUp) {
  const auto paths = two_paths();
  const PlotLayout layout(paths, 800);
  EXPECT_NEAR(layout.pixel_x(1.0) - layout.pixel_x(0.0), layout.pixel_y(0.0) - layout.pixel_y(1.0), 1e-9);
  for (const auto& path : paths)
    for (const FloorPoint& p : path) {
      EXPECT_GE(layout.pixel_x(p.x), layout.label_margin());
      EXPECT_LE(layout.pixel_x(p.x), 800);
      EXPECT_GE(layout.pixel_y(p.y), 0);
      EXPECT_LE(layout.pixel_y(p.y), 800 - layout.label_margin());
    }
}

TEST(FloorPlot, RefusesAnUnusableSizeOrAnEmptyPath) {
  EXPECT_THROW(render_floor_plot(two_paths(), 10), Error);
  EXPECT_THROW(render_floor_plot({FloorPath{}}, 400), Error);
}

TEST(FloorPlot, WriteLeavesNoFileInAMissingFolder) {
  const auto path = std::filesystem::temp_directory_path() / "troupe_no_such_dir" / "plot.png";
  EXPECT_THROW(write_png(path.string(), render_floor_plot(two_paths(), 100)), Error);
  EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace troupe::viewer
