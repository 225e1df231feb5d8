#pragma once
// Training the Dance-Beat Navigator on a prepared cache (tcdiff_reference.md §2.4).
//
// Each step takes `batch` windows of one dancer count, turns their root x, y (motion channels
// 4-5, normalized with the cache's 151-d normalizer) into trajectories, cuts one W + step
// teacher-forcing window at a random offset shared by the batch (as the official trainer
// does) and takes an AdamW step on L_dbn. The learning rate drops to lr_decay x after
// lr_milestone of the steps (official: x0.05 after 60k of 800k iterations).
//
// Validation on "val" (skipped when the cache has none), per window: the teacher-forced loss,
// and a roll-out from the first W ground-truth frames to the window's end, smoothed and in
// metres as generation makes it, against the ground truth of the frames it predicted:
// ADE / FDE (m), the smallest inter-dancer distance (m) and the fraction of frames with some
// pair closer than 0.4 m.
//
// Padded caches (`troupe data prepare --pad-to`): the losses and the attention take the
// batch's dancer mask, and validation rolls out each window's real dancers alone.
#include <string>

#include "model/dbn/checkpoint.h"
#include "model/dbn/navigator.h"
#include "train/loop.h"

namespace troupe::train {

constexpr int64_t kDbnRunVersion = 1;
inline const model::CheckpointFormat kDbnRunFormat{"troupe-train-dbn", kDbnRunVersion};

struct DbnTrainOptions {
  int64_t batch = 64;
  // AdamW as the official trainer sets it (tcdiff_reference.md §2.4).
  double lr = 2e-3;
  double adam_beta1 = 0.5;
  double adam_beta2 = 0.9;
  double weight_decay = 1e-6;
  int64_t total_steps = 1000;  // places the LR milestone
  // The official milestone is at 7.5% of its 800k steps; a short run would then spend almost
  // all of its steps at the low rate, so the default drops later.
  double lr_milestone = 0.5;
  double lr_decay = 0.05;
  double clip_grad_norm = 0;  // 0: off (the official trainer does not clip)
  // Std of Gaussian noise added to the input trajectories (normalized units), not to the
  // targets: the roll-out feeds on its own imperfect output, so the model should learn to
  // steer back from positions slightly off the data. 0: off (the official trainer).
  double input_noise = 0;
  int64_t validation_windows = 64;
  double close_distance = 0.4;  // metres: closer pairs count as collisions in validation
  torch::Device device = torch::kCPU;  // where the DBN trains (model/common/device.h)
};

// AdamW over `parameters` with the options' rate, betas and weight decay.
torch::optim::AdamW dbn_optimizer(const std::vector<torch::Tensor>& parameters, const DbnTrainOptions& options);

class DbnTrainer : public Trainee {
 public:
  // Throws Error when the config does not fit the cache: another music width, or W + step
  // longer than the cache's windows.
  DbnTrainer(const data::DatasetCache& cache, const dbn::DbnConfig& config, const DbnTrainOptions& options);

  model::CheckpointFormat checkpoint_format() const override { return kDbnRunFormat; }
  std::vector<torch::Tensor> parameters() const override { return model_->parameters(); }
  LossTerms train_step(const StepContext& context) override;
  double learning_rate(int64_t step) const override;
  LossTerms validate() override;
  void save(torch::serialize::OutputArchive& archive) const override;
  void load(torch::serialize::InputArchive& archive) override;
  nlohmann::json describe() const override;

  dbn::DanceBeatNavigator& model() { return model_; }

 private:
  struct TrajectoryBatch {
    torch::Tensor normalized;  // (B, C, L, 2) root x, y through the 151-d normalizer
    torch::Tensor metres;      // (B, C, L, 2) the same, un-normalized
    torch::Tensor music;       // (B, L, F)
    torch::Tensor present;     // (B, C) bool, false for padding dancers
  };
  TrajectoryBatch trajectories(const std::string& split, const std::vector<int64_t>& windows) const;

  const data::DatasetCache& cache_;
  DbnTrainOptions options_;
  model::TrainingData data_;
  std::string split_;
  WindowSampler sampler_;
  std::vector<std::vector<int64_t>> validation_;
  dbn::DanceBeatNavigator model_;
  torch::optim::AdamW optimizer_;
};

// A DBN run's checkpoint as generation needs it (errors name the path).
dbn::TrainedDbn load_trained_dbn(const std::string& checkpoint_path);  

}  // namespace troupe::train
