#include "generate/model_description.h"

#include <nlohmann/json.hpp>

#include <cstdint>

#include "core/error.h"
#include "core/input.h"

namespace troupe::generate {

ModelDescription parse_model_description(const std::string& text, const std::string& path) {
  try {
    const auto j = nlohmann::json::parse(text);
    if (!j.is_object() || j.value("format", "") != kModelFormat) fail_file(path, "not a Troupe model description");
    const auto& stamp = j.at("version");
    if (!stamp.is_number_integer()) fail_file(path, "malformed model description: \"version\" is not an integer");
    const int64_t version = stamp.get<int64_t>();
    if (version < kOldestModelVersion || version > kModelVersion) {
      fail_file(path, "model format version " + std::to_string(version) + ", this build reads versions " +
                          std::to_string(kOldestModelVersion) + " to " + std::to_string(kModelVersion));
    }
    ModelDescription description;
    description.version = static_cast<int>(version);
    description.id = j.at("id").get<std::string>();
    if (j.contains("card")) {
      if (!j["card"].is_object()) fail_file(path, "malformed model description: \"card\" is not an object");
      description.card = j["card"];
    }
    return description;
  } catch (const nlohmann::json::exception& e) {
    fail_file(path, "malformed model description: " + clip(e.what()));
  }
}

}  // namespace troupe::generate
