// The motion-file reader (export/motion_file.h) on arbitrary files: what `troupe export`, `view`
// and `eval` read, from the zip up to the tensors, their shapes, values and fps.
#include <cstdint>
#include <string>

#include "export/motion_file.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = troupe::fuzz::input_file(data, size, ".npz");
  troupe::fuzz::expect_only_troupe_errors([&] { troupe::exporting::read_group_motion(path); });
  return 0;
}
