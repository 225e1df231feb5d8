// The safe pickle reader (data/pickle.h) on arbitrary bytes: dataset pickles come from strangers.
#include <cstdint>
#include <string>

#include "data/pickle.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  troupe::fuzz::expect_only_troupe_errors([&] { troupe::data::parse_pickle(bytes, "fuzz.pkl"); });
  return 0;
}
