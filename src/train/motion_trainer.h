#pragma once
// Training the trajectory-controllable denoiser on a prepared cache (tcdiff_reference.md §3.7).
//
// Each step takes `batch` windows of one dancer count (paper fusion: always the config's
// count; count-agnostic fusion: counts drawn by their share of the windows), normalizes the
// 151-d motion with the cache's normalizer, draws t, noise and music dropout
// (TrajectoryDiffusion::training_losses) and takes an Adan step, then updates the weight EMA
// that sampling uses. Validation: the same losses on a fixed set of "val" windows with fixed
// t and noise, for the live model in eval mode. On a padded cache (`troupe data prepare
// --pad-to C`) both take the batch's dancer mask: the padding dancers never count.
#include <string>
#include <vector>

#include "diffusion/trajectory_diffusion.h"
#include "model/tcdiff/checkpoint.h"
#include "model/tcdiff/denoiser.h"
#include "train/adan.h"
#include "train/ema.h"
#include "train/loop.h"

namespace troupe::train {

constexpr int64_t kMotionRunVersion = 1;
inline const model::CheckpointFormat kMotionRunFormat{"troupe-train-motion", kMotionRunVersion};

struct MotionTrainOptions {
  int64_t batch = 16;
  // Adan's learning rate. The official 5e-5 suits 8 GPU-days; short CPU runs of the tiny and
  // small models learn visibly only with more (motion_train_defaults).
  double lr = 5e-5;
  // Cosine annealing: the rate falls from lr to lr * lr_final over total_steps (1: constant).
  double lr_final = 1.0;
  int64_t total_steps = 0;
  std::string init;  // where start_from's weights came from, recorded in config.json
  // EMA decay (official 0.9999), warmed up as min(beta, (1 + k) / (10 + k)) after k updates,
  // so the average is usable long before 1 / (1 - beta) steps.
  double ema_beta = 0.9999;
  double clip_grad_norm = 0;        // 0: off (the official trainer does not clip)
  std::vector<int64_t> dancers;     // dancer counts to train on; empty: every count the model serves
  int64_t validation_windows = 32;
  torch::Device device = torch::kCPU;  // where the denoiser trains (model/common/device.h)
};

// The defaults for a preset: "paper" keeps the official lr 5e-5 and beta 0.9999; "small"
// (lr 4e-4, Adan's own default) and "tiny" (lr 1e-3) use beta 0.999.
MotionTrainOptions motion_train_defaults(const std::string& preset);

class MotionTrainer : public Trainee {
 public:
  // The config's window is set to the cache's (the denoiser runs on any length). Throws Error
  // when the music widths differ or the cache has no windows with a count the model serves
  // (paper fusion: exactly config.dancers).
  MotionTrainer(const data::DatasetCache& cache, const tcdiff::TcdiffConfig& config, const MotionTrainOptions& options);

  model::CheckpointFormat checkpoint_format() const override { return kMotionRunFormat; }
  std::vector<torch::Tensor> parameters() const override { return model_->parameters(); }
  LossTerms train_step(const StepContext& context) override;
  double learning_rate(int64_t step) const override;
  LossTerms validate() override;
  void save(torch::serialize::OutputArchive& archive) const override;
  void load(torch::serialize::InputArchive& archive) override;
  nlohmann::json describe() const override;

  tcdiff::Denoiser& model() { return model_; }
  // Fine-tuning: starts both the live weights and their EMA from `weights` (same config; the
  // cache must have the normalizer and features they were trained with). A resumed run's
  // checkpoint replaces them.
  void start_from(const tcdiff::TrainedMotion& weights);
  // The EMA weights in a model of the same config (what generation samples with).
  tcdiff::Denoiser averaged_model() const;

 private:
  // The diffusion losses of cache windows (normalized x0 (B, C, L, 151), music (B, L, F)).
  diffusion::MotionLosses losses(const std::string& split, const std::vector<int64_t>& windows);
  void use_normalizer(const motion::Normalizer& normalizer);

  const data::DatasetCache& cache_;
  MotionTrainOptions options_;
  model::TrainingData data_;
  std::string split_;
  tcdiff::Denoiser model_;
  diffusion::TrajectoryDiffusion diffusion_;
  WindowSampler sampler_;
  std::vector<std::vector<int64_t>> validation_;
  Adan optimizer_;
  Ema ema_;
};

// A motion run's checkpoint as generation needs it, its EMA weights (errors name the path).
tcdiff::TrainedMotion load_trained_motion(const std::string& checkpoint_path);

}  // namespace troupe::train
