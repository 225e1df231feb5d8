#pragma once
// model.json, the description at the top of a model directory (generate/models.h): its format
// stamp, version and id. Kept apart from the networks so it can be read (and fuzzed) without
// libtorch.
#include <string>

namespace troupe::generate {

constexpr const char* kModelFormat = "troupe-model";
constexpr int kModelVersion = 1;

// The id of the model described by `text`, the contents of `path`. Throws Error naming `path`:
// malformed JSON, another format, a version that is not kModelVersion's integer, no string id.
std::string parse_model_description(const std::string& text, const std::string& path);

}  // namespace troupe::generate
