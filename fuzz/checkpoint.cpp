// A version-1 model folder's dbn.pt on arbitrary files: libtorch's archive reader (after our CRC
// check of every member), our format stamp, the stored config (checked, and bounded against the
// weights the file holds, before the network is built), the weights, the training data's
// description and the step. Training checkpoints go through the same loader.
#include <cstdint>
#include <string>

#include "fuzz_input.h"
#include "generate/model_files.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = troupe::fuzz::input_file(data, size, ".pt");
  troupe::fuzz::expect_only_troupe_errors([&] { troupe::generate::load_dbn_file(path, 1); });
  return 0;
}
