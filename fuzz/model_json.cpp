// model.json (generate/model_description.h) on arbitrary text: a model directory is shared like a
// dataset, so its description is untrusted input.
#include <cstdint>
#include <string>

#include "fuzz_input.h"
#include "generate/model_description.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  troupe::fuzz::expect_only_troupe_errors([&] { troupe::generate::parse_model_description(text, "model.json"); });
  return 0;
}
