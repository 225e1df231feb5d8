#pragma once
// Saving and loading a DBN as config + weights through torch::serialize archives (the plumbing
// is model/common/checkpoint.h). The archive functions let a trainer put the model next to its
// optimizer state and normalizer in one checkpoint; the path functions write atomically and
// stamp the file's format.
#include <torch/torch.h>

#include <string>

#include "model/dbn/navigator.h"
#include "model/common/checkpoint.h"
#include "model/common/training_data.h"

namespace troupe::dbn {

// A trained DBN with the description of the data it was trained on: what generation, packing and
// fine-tuning take from a run's checkpoint or a model directory.
struct TrainedDbn {
  DanceBeatNavigator model;
  troupe::model::TrainingData data;
  int64_t steps = 0;
};

constexpr int64_t kDbnCheckpointVersion = 1;
inline const model::CheckpointFormat kDbnCheckpointFormat{"troupe-dbn", kDbnCheckpointVersion};

// Writes "dbn.config.<field>" for every DbnConfig field and the weights under "dbn.weights".
// Archive: a torch::serialize::OutputArchive (training checkpoints) or a model::NpzArchiveWriter
// (a model folder's dbn.npz); instantiated for both.
template <class Archive>
void save_dbn(Archive& archive, const DanceBeatNavigator& model);
// Rebuilds the model from the stored config (a field the file lacks keeps its default) and
// loads its weights. Missing weights, an invalid config or a weight of the wrong shape throw
// troupe::Error. Archive: a torch::serialize::InputArchive or a model::NpzArchiveReader.
template <class Archive>
DanceBeatNavigator load_dbn(Archive& archive);

void save_dbn(const std::string& path, const DanceBeatNavigator& model);  // atomic
DanceBeatNavigator load_dbn(const std::string& path);                     // errors name the path

}  // namespace troupe::dbn
