#pragma once
// model.json, the description at the top of a model directory (generate/models.h): its format
// stamp, version, id and card. Kept apart from the networks so it can be read (and fuzzed)
// without libtorch.
#include <nlohmann/json.hpp>

#include <string>

namespace troupe::generate {

constexpr const char* kModelFormat = "troupe-model";
// Version 2 keeps the networks in .npz files (dbn.npz, denoiser.npz); version 1 kept them in
// libtorch archives (dbn.pt, motion.pt), still read.
constexpr int kModelVersion = 2;
constexpr int kOldestModelVersion = 1;

struct ModelDescription {
  int version = kModelVersion;
  std::string id;
  nlohmann::json card = nlohmann::json::object();  // what `troupe model pack` recorded; {} if absent
};

// The description in `text`, the contents of `path`. Throws Error naming `path`: malformed JSON,
// another format, a version outside kOldestModelVersion..kModelVersion, no string id, a card that
// is not an object.
ModelDescription parse_model_description(const std::string& text, const std::string& path);

}  // namespace troupe::generate
