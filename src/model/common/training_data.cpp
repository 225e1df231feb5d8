#include "model/common/training_data.h"

#include "core/error.h"
#include "model/common/checkpoint.h"

namespace troupe::model {

void TrainingData::save(torch::serialize::OutputArchive& archive) const {
  normalizer.save(archive, "data.normalizer");
  write_int(archive, "data.features", static_cast<int64_t>(features));
  write_int(archive, "data.window", window);
  write_int(archive, "data.pad_to", pad_to);
  write_string(archive, "data.fingerprint", fingerprint);
}

TrainingData TrainingData::load(torch::serialize::InputArchive& archive) {
  TrainingData d;
  d.normalizer = motion::Normalizer::load(archive, "data.normalizer");
  const int64_t features = read_int(archive, "data.features");
  if (features != static_cast<int64_t>(audio::FeatureSet::kEdge35) &&
      features != static_cast<int64_t>(audio::FeatureSet::kBailando438))
    throw Error("unknown music feature set " + std::to_string(features));
  d.features = static_cast<audio::FeatureSet>(features);
  d.window = read_int(archive, "data.window");
  c10::IValue pad_to;  // absent from checkpoints made before padding existed
  if (archive.try_read("data.pad_to", pad_to)) {
    if (!pad_to.isInt()) throw Error("'data.pad_to' is not an integer");
    d.pad_to = pad_to.toInt();
  }
  d.fingerprint = read_string(archive, "data.fingerprint");
  return d;
}

void TrainingData::require_same(const TrainingData& other) const {
  if (other.fingerprint != fingerprint)
    throw Error("the checkpoint was trained on another dataset cache (other data or preparation options)");
}

}  // namespace troupe::model
