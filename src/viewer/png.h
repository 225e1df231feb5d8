#pragma once
// PNG output through libpng.
#include <string>

#include "viewer/image.h"

namespace troupe::viewer {

// The image as PNG bytes (8-bit RGB).
std::string encode_png(const RgbImage& image);
// Writes the PNG atomically; throws troupe::Error naming `path` on failure.
void write_png(const std::string& path, const RgbImage& image);

}  // namespace troupe::viewer
