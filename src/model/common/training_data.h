#pragma once
// What a trained network needs to know of the data it was trained on, kept in its checkpoint
// and in a packed model's files, so that generation needs no dataset: the normalizer, the music
// feature set, the window and the padding.
#include <torch/torch.h>

#include <string>

#include "audio/features.h"
#include "motion/normalizer.h"

namespace troupe::model {

struct TrainingData {
  motion::Normalizer normalizer;  // 151-d, fitted on the training split
  audio::FeatureSet features = audio::FeatureSet::kEdge35;
  int64_t window = 0;  // cache window L, frames
  // The cache's pad_to (0: none): a model trained padded to C has learned to ignore padding
  // dancers, so generation may pad fewer dancers up to C. Older checkpoints read as 0.
  int64_t pad_to = 0;
  std::string fingerprint;  // the cache's, to refuse resuming on other data

  // Under "data.*" in a torch::serialize archive or an NpzArchiveWriter/Reader
  // (model/common/checkpoint.h).
  template <class Archive>
  void save(Archive& archive) const;
  template <class Archive>
  static TrainingData load(Archive& archive);
  // Throws Error unless `other` (a checkpoint's) is the same data.
  void require_same(const TrainingData& other) const;
};

}  // namespace troupe::model
