// The .npz reader (core/npz.h) on arbitrary files: zip structure through libzip, then each
// member's .npy. The budget is small so that a member the budget admits cannot exhaust the
// fuzzer's memory limit; the default budget is the same code path.
#include <cstdint>
#include <string>

#include "core/npz.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = troupe::fuzz::input_file(data, size, ".npz");
  troupe::fuzz::expect_only_troupe_errors([&] { troupe::read_npz(path, size_t{16} << 20); });
  return 0;
}
