#include "generate/model_description.h"

#include <nlohmann/json.hpp>

#include <cstdint>

#include "core/error.h"
#include "core/input.h"

namespace troupe::generate {

std::string parse_model_description(const std::string& text, const std::string& path) {
  try {
    const auto j = nlohmann::json::parse(text);
    if (!j.is_object() || j.value("format", "") != kModelFormat) fail_file(path, "not a Troupe model description");
    const auto& stamp = j.at("version");
    if (!stamp.is_number_integer()) fail_file(path, "malformed model description: \"version\" is not an integer");
    const int64_t version = stamp.get<int64_t>();
    if (version != kModelVersion) {
      fail_file(path, "model format version " + std::to_string(version) + ", this build reads version " +
                          std::to_string(kModelVersion));
    }
    return j.at("id").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    fail_file(path, "malformed model description: " + clip(e.what()));
  }
}

}  // namespace troupe::generate
