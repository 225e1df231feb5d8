// A model directory's dbn.pt on arbitrary files: libtorch's archive reader, our format stamp, the
// stored config (checked, and bounded against the weights the file holds, before the network is
// built), the weights, the training data's description and the step. Model folders are shared
// like datasets, so a checkpoint is untrusted input too.
#include <cstdint>
#include <string>

#include "fuzz_input.h"
#include "model/common/checkpoint.h"
#include "model/common/training_data.h"
#include "model/dbn/checkpoint.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = troupe::fuzz::input_file(data, size, ".pt");
  troupe::fuzz::expect_only_troupe_errors([&] {
    troupe::model::load_checkpoint(path, {"troupe-model-dbn", 1}, [](torch::serialize::InputArchive& archive) {
      troupe::dbn::load_dbn(archive);
      troupe::model::TrainingData::load(archive);
      return troupe::model::read_int(archive, "run.step");
    });
  });
  return 0;
}
