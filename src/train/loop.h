#pragma once
// The training loop both trainers share: step timing, logging and checkpoint cadence,
// validation, resume and progress reports. A trainer supplies one optimizer step, a
// validation pass and its part of the checkpoint (a Trainee); the loop owns everything else.
//
// Files in the output folder OUT:
//   OUT/config.json      what the run is (model config, data, options), human-readable
//   OUT/train_log.jsonl  one JSON object per log interval and per validation
//   OUT/checkpoint.pt    the whole run (written atomically every checkpoint_every steps and at the end)
//
// Determinism: before step k the loop seeds torch's generator and the trainer's sampler RNG
// from (seed, k) alone, so no generator state has to be saved and a resumed run draws exactly
// what the uninterrupted run would have drawn, with any number of processes.
//
// Several processes (distributed.h): each trains on its shard of every batch, the gradients and
// the logged terms are averaged over them, validation runs in each (the same numbers), and rank
// 0 alone writes config.json, the log and the checkpoint.
#include <torch/torch.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "audio/features.h"
#include "data/cache.h"
#include "model/common/batch_shard.h"
#include "motion/normalizer.h"
#include "model/common/checkpoint.h"
#include "model/common/training_data.h"
#include "train/distributed.h"

namespace troupe::train {

// Named scalars, e.g. {"loss", 0.12}, {"recon", 0.05}.
using LossTerms = std::vector<std::pair<std::string, double>>;

// What one optimizer step gets from the loop.
struct StepContext {
  int64_t step = 0;
  std::mt19937_64& rng;  // the step's sampler stream, the same in every process
  const World& world;
  GradientSync& gradients;

  // This process's shard of a global batch of `batch` samples (all of it in one process).
  model::BatchShard shard(int64_t batch) const { return model::BatchShard::of_rank(batch, world.rank(), world.size()); }
  // Call after loss.backward(): the gradients become their means over the processes.
  void average_gradients() const { gradients.finish(); }
};

// What the loop needs from a network's trainer. In data-parallel training every process runs
// the same trainee on its shard of each batch (distributed.h).
class Trainee {
 public:
  virtual ~Trainee() = default;
  virtual model::CheckpointFormat checkpoint_format() const = 0;
  // The parameters the optimizer trains (their gradients are averaged over the processes).
  virtual std::vector<torch::Tensor> parameters() const = 0;
  // One optimizer step: draws the global batch from context.rng, trains on context.shard of it
  // (declared with a model::ShardScope around the forward pass), calls
  // context.average_gradients() between backward and the optimizer; returns the loss terms of
  // its shard.
  virtual LossTerms train_step(const StepContext& context) = 0;
  virtual double learning_rate(int64_t step) const = 0;
  // Metrics on the validation split; empty when there is none.
  virtual LossTerms validate() = 0;
  // The trainer's part of the checkpoint (model, optimizer, data). load throws troupe::Error
  // when the checkpoint belongs to another config or dataset.
  virtual void save(torch::serialize::OutputArchive& archive) const = 0;
  virtual void load(torch::serialize::InputArchive& archive) = 0;
  // For config.json.
  virtual nlohmann::json describe() const = 0;
};

struct LoopOptions {
  std::string out_dir;
  int64_t steps = 1000;            // total, counting steps done before a resume
  int64_t log_every = 50;
  int64_t checkpoint_every = 500;
  int64_t validate_every = 500;    // 0: never
  uint64_t seed = 42;              // ignored on resume: the run keeps the seed it started with
  bool resume = false;             // continue from OUT/checkpoint.pt (an error when there is none)
  // The processes sharing the run (null: this one alone). Results do not depend on their number.
  const World* world = nullptr;
  // After every step, in the writing process: (steps done, total, this step's loss terms).
  std::function<void(int64_t, int64_t, const LossTerms&)> progress;
};

struct LoopResult {
  int64_t first_step = 0;      // 0, or the step the run resumed from
  int64_t steps = 0;           // total steps done
  LossTerms last_train, last_validation;
  double seconds_per_step = 0;  // mean over the steps of this call
};

std::string checkpoint_path(const std::string& out_dir);  // OUT/checkpoint.pt

// Runs (or resumes) training to options.steps. Errors (unwritable OUT, missing or foreign
// checkpoint) throw troupe::Error naming the path.
LoopResult run_training(Trainee& trainee, const LoopOptions& options);

// The description of the data a run trains on, from its cache (kept in its checkpoint).
model::TrainingData training_data_of(const data::DatasetCache& cache);

// Training windows of a split, one dancer count per batch: a count is drawn with probability
// proportional to its number of windows, then `batch` windows of that count with replacement.
class WindowSampler {
 public:
  // `split` is "train", or "all" for datasets without split lists. `counts` are the dancer
  // counts to keep; throws Error naming the split when none of them has windows.
  WindowSampler(const data::DatasetCache& cache, const std::string& split, const std::vector<int64_t>& counts);
  std::vector<int64_t> draw(std::mt19937_64& rng, int64_t batch) const;  // window indices
  const std::vector<int64_t>& counts() const { return counts_; }

 private:
  std::vector<int64_t> counts_;
  std::vector<std::vector<int64_t>> windows_;  // per count
  int64_t total_ = 0;
};

// "train" when the cache has split lists, else "all".
std::string training_split(const data::DatasetCache& cache);
// The dancer counts of `split` a model can train on: those in [1, max_dancers] and, when
// `only` is non-empty, in `only`. Warns (spdlog) about counts it drops.
std::vector<int64_t> trainable_counts(const data::DatasetCache& cache, const std::string& split, int64_t max_dancers,
                                      const std::vector<int64_t>& only = {});

// A fixed validation set: up to `max_windows` windows of "val" with the given counts, evenly
// spread over the split, grouped into batches of one count and at most `batch` windows.
// Empty when the cache has no "val" split.
std::vector<std::vector<int64_t>> validation_batches(const data::DatasetCache& cache, const std::vector<int64_t>& counts,
                                                     int64_t max_windows, int64_t batch);

// config.json's description of the cache: its options and source.
nlohmann::json cache_json(const data::DatasetCache& cache);
// A trainer's describe(): which network, its config, the data it samples and its options.
nlohmann::json run_description(const std::string& model, const nlohmann::json& config, const data::DatasetCache& cache,
                               const std::string& split, const WindowSampler& sampler, size_t validation_batches,
                               const nlohmann::json& options);

// A module holder moved to `device` (for member initializers, before an optimizer takes its
// parameters).
template <class ModuleHolder>
ModuleHolder on_device(ModuleHolder module, const torch::Device& device) {
  module->to(device);
  return module;
}

// A batch tensor on `device` (undefined stays undefined: an absent dancer mask).
inline torch::Tensor on_device(const torch::Tensor& tensor, const torch::Device& device) {
  return tensor.defined() ? tensor.to(device) : tensor;
}

// Copies parameters and buffers between two modules of the same architecture (a loaded
// checkpoint into the live model, whose tensors the optimizer holds).
void copy_weights(const torch::nn::Module& from, torch::nn::Module& to);

// Scales the gradients of `parameters` to a total norm of at most max_norm (0: off).
void clip_gradients(const std::vector<torch::Tensor>& parameters, double max_norm);

// Mean of each term over several evaluations with the same names.
LossTerms mean_terms(const std::vector<LossTerms>& terms);

}  // namespace troupe::train
