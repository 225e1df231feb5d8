// The .npy reader (core/npy.h) on arbitrary bytes: headers, shapes, dtypes and data sizes.
#include <cstdint>
#include <string>

#include "core/npy.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  troupe::fuzz::expect_only_troupe_errors([&] { troupe::parse_npy(bytes, "fuzz.npy"); });
  return 0;
}
