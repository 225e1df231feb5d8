// The AIOZ-GDance sequence reader (data/aioz.h) on arbitrary pickles: keys, shapes, dancer
// counts and values of a dataset's motions_smpl/<seq>.pkl, then the Y-up -> Z-up conversion.
#include <cstdint>
#include <string>

#include "data/aioz.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = troupe::fuzz::input_file(data, size, ".pkl");
  troupe::fuzz::expect_only_troupe_errors([&] { troupe::data::read_sequence(path, "fuzz"); });
  return 0;
}
