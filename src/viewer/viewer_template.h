#pragma once
// The viewer page before troupe fills it in: index.html with three.js and viewer/web/src bundled
// into it. The definition is generated at build time (viewer/web/build.mjs).
#include <string_view>

namespace troupe::viewer {

std::string_view viewer_template();

}  // namespace troupe::viewer
