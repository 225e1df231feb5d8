// Checkpoint loading (model/common/checkpoint.h) on arbitrary files: libtorch's archive reader, then
// our format stamp and the run metadata every model file holds. Model folders are shared like
// datasets, so a checkpoint is untrusted input too.
#include <cstdint>
#include <string>

#include "fuzz_input.h"
#include "model/common/checkpoint.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = troupe::fuzz::input_file(data, size, ".pt");
  troupe::fuzz::expect_only_troupe_errors([&] {
    troupe::model::load_checkpoint(path, {"troupe-model-dbn", 1}, [](torch::serialize::InputArchive& archive) {
      return troupe::model::read_int(archive, "run.step");
    });
  });
  return 0;
}
