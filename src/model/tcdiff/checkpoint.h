#pragma once
// Saving and loading the denoiser as config (fusion mode included) + weights, through the
// shared plumbing of model/common/checkpoint.h. The archive functions let a trainer store the model
// (and its EMA twin) inside a run checkpoint; the path functions write atomically and stamp
// the file's format.
#include <torch/torch.h>

#include <string>

#include "model/tcdiff/denoiser.h"
#include "model/common/checkpoint.h"
#include "model/common/training_data.h"

namespace troupe::tcdiff {

// A trained denoiser with the description of the data it was trained on: what generation, packing and
// fine-tuning take from a run's checkpoint or a model directory.
struct TrainedMotion {
  Denoiser model;  // the EMA weights of its run
  troupe::model::TrainingData data;
  int64_t steps = 0;
};

constexpr int64_t kDenoiserCheckpointVersion = 1;
inline const model::CheckpointFormat kDenoiserCheckpointFormat{"troupe-denoiser", kDenoiserCheckpointVersion};

// "paper" or "count-agnostic", the CLI's names; parse_fusion_mode throws Error for others.
std::string fusion_mode_name(FusionMode mode);
FusionMode parse_fusion_mode(const std::string& name);

// Writes "<key>.config.<field>" for every field and the weights under "<key>.weights". `key`
// lets a training run store the live model and its EMA average side by side. Archive: a
// torch::serialize::OutputArchive (training checkpoints) or a model::NpzArchiveWriter (a model
// folder's denoiser.npz); instantiated for both.
template <class Archive>
void save_denoiser(Archive& archive, const Denoiser& model, const std::string& key = "denoiser");
// Rebuilds the denoiser from the stored config (a field the file lacks keeps its default) and
// loads its weights; missing weights, a config that cannot be built or a weight of the wrong
// shape throw troupe::Error. Archive: a torch::serialize::InputArchive or a
// model::NpzArchiveReader.
template <class Archive>
Denoiser load_denoiser(Archive& archive, const std::string& key = "denoiser");

void save_denoiser(const std::string& path, const Denoiser& model);  // atomic
Denoiser load_denoiser(const std::string& path);                     // errors name the path

}  // namespace troupe::tcdiff
