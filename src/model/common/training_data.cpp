#include "model/common/training_data.h"

#include "core/error.h"
#include "model/common/checkpoint.h"
#include "model/common/npz_archive.h"

namespace troupe::model {

template <class Archive>
void TrainingData::save(Archive& archive) const {
  write_tensor(archive, "data.normalizer.scale", normalizer.scale());
  write_tensor(archive, "data.normalizer.offset", normalizer.offset());
  write_int(archive, "data.features", static_cast<int64_t>(features));
  write_int(archive, "data.window", window);
  write_int(archive, "data.pad_to", pad_to);
  write_string(archive, "data.fingerprint", fingerprint);
}

template <class Archive>
TrainingData TrainingData::load(Archive& archive) {
  TrainingData d;
  d.normalizer = motion::Normalizer::from_stored(read_tensor(archive, "data.normalizer.scale"),
                                                 read_tensor(archive, "data.normalizer.offset"));
  const int64_t features = read_int(archive, "data.features");
  if (features != static_cast<int64_t>(audio::FeatureSet::kEdge35) &&
      features != static_cast<int64_t>(audio::FeatureSet::kBailando438))
    throw Error("unknown music feature set " + std::to_string(features));
  d.features = static_cast<audio::FeatureSet>(features);
  d.window = read_int(archive, "data.window");
  try_read_int(archive, "data.pad_to", d.pad_to);  // absent from checkpoints made before padding existed
  d.fingerprint = read_string(archive, "data.fingerprint");
  return d;
}

template void TrainingData::save(torch::serialize::OutputArchive&) const;
template void TrainingData::save(NpzArchiveWriter&) const;
template TrainingData TrainingData::load(torch::serialize::InputArchive&);
template TrainingData TrainingData::load(NpzArchiveReader&);

void TrainingData::require_same(const TrainingData& other) const {
  if (other.fingerprint != fingerprint)
    throw Error("the checkpoint was trained on another dataset cache (other data or preparation options)");
}

}  // namespace troupe::model
