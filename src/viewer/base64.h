#pragma once
// Standard base64 (RFC 4648, with padding), how the viewer page carries binary arrays and audio.
#include <cstddef>
#include <string>

namespace troupe::viewer {

std::string base64_encode(const void* data, size_t size);

}  // namespace troupe::viewer
