#include "train/dbn_trainer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "core/error.h"
#include "model/dbn/checkpoint.h"
#include "model/dbn/generate.h"
#include "model/dbn/losses.h"
#include "motion/representation.h"

namespace troupe::train {
namespace {

// Returns `cache` after checking that the config can train on it (valid, same music width,
// windows long enough), so the constructor checks before anything else reads the cache.
const data::DatasetCache& fitting_cache(const data::DatasetCache& cache, const dbn::DbnConfig& config) {
  config.validate();
  const auto& options = cache.manifest().options;
  const int64_t music = data::music_dim(options.features);
  if (config.music_dim != music)
    throw Error("the DBN config expects " + std::to_string(config.music_dim) + "-d music but the dataset cache has " +
                std::to_string(music) + "-d features: prepare the cache with the features the config was made for");
  const int64_t needed = config.window + config.step;
  if (options.window < needed)
    throw Error("the DBN config needs windows of W + step = " + std::to_string(needed) +
                " frames but the dataset cache's windows are " + std::to_string(options.window) +
                ": prepare the cache with a larger --window (at least " + std::to_string(needed) + ")");
  return cache;
}

// Sums over validation batches, divided at the end.
struct ValidationTotals {
  double windows = 0, loss = 0, ade = 0, fde = 0;
  double still_ade = 0, still_fde = 0;  // the naive baseline: the last seed frame held still
  double group_frames = 0, close_frames = 0;  // frames of multi-dancer windows, those with a close pair
  double min_distance = std::numeric_limits<double>::infinity();

  LossTerms terms() const {
    LossTerms t{{"loss", loss / windows},
                {"ade_m", ade / windows},
                {"fde_m", fde / windows},
                {"still_ade_m", still_ade / windows},
                {"still_fde_m", still_fde / windows}};
    if (group_frames > 0) {
      t.emplace_back("min_distance_m", min_distance);
      t.emplace_back("close_fraction", close_frames / group_frames);
    }
    return t;
  }
};

// Distances of every dancer pair: (B, C, T, 2) -> (B, pairs, T).
torch::Tensor pair_distances(const torch::Tensor& positions) {
  const int64_t C = positions.size(1);
  const auto pairs = torch::triu_indices(C, C, 1, torch::TensorOptions().dtype(torch::kLong));
  return (positions.index_select(1, pairs[0]) - positions.index_select(1, pairs[1])).norm(2, -1);
}

// Adds B times the mean position error and the mean last-frame error (m) of `predicted` against
// `truth`, both (B, C, T, 2).
void add_errors(const torch::Tensor& predicted, const torch::Tensor& truth, double& ade, double& fde) {
  const auto error = (predicted - truth).norm(2, -1);  // (B, C, T)
  const auto B = static_cast<double>(truth.size(0));
  ade += error.mean().item<double>() * B;
  fde += error.select(2, -1).mean().item<double>() * B;
}

// The windows of a batch by their number of real dancers: (count, window indices (n,) long).
std::map<int64_t, torch::Tensor> windows_by_real_count(const torch::Tensor& present) {
  const auto real = present.sum(1).to(torch::kCPU);  // (B,)
  std::map<int64_t, std::vector<int64_t>> groups;
  for (int64_t b = 0; b < real.size(0); ++b) groups[real[b].item<int64_t>()].push_back(b);
  std::map<int64_t, torch::Tensor> indices;
  const auto options = torch::TensorOptions().dtype(torch::kLong).device(present.device());
  for (const auto& [count, windows] : groups) indices[count] = torch::tensor(windows, options);
  return indices;
}

// Rolls windows out from their first W true frames as generation does and adds the metrics.
// normalized, metres (B, C, L, 2) and music (B, L, F) of windows whose C dancers are all real.
void add_roll_out_metrics(dbn::DanceBeatNavigator& model, const motion::Normalizer& normalizer, double close_distance,
                          const torch::Tensor& normalized, const torch::Tensor& metres, const torch::Tensor& music,
                          ValidationTotals& totals) {
  const int64_t B = normalized.size(0), C = normalized.size(1), L = normalized.size(2);
  const int64_t W = model->config().window;
  // Seeded with the first W true frames, as the official test; scored on the frames it made.
  const auto generated =
      dbn::generate_trajectories(model, normalized.narrow(2, 0, W), music, L, &normalizer).narrow(2, W, L - W);
  const auto truth = metres.narrow(2, W, L - W);
  add_errors(generated, truth, totals.ade, totals.fde);
  add_errors(metres.narrow(2, W - 1, 1).expand_as(truth), truth, totals.still_ade, totals.still_fde);
  if (C < 2) return;
  const auto distances = pair_distances(generated);  // (B, pairs, L - W)
  totals.min_distance = std::min(totals.min_distance, distances.min().item<double>());
  totals.close_frames += (distances < close_distance).any(1).sum().item<double>();
  totals.group_frames += static_cast<double>(B * (L - W));
}

}  // namespace

torch::optim::AdamW dbn_optimizer(const std::vector<torch::Tensor>& parameters, const DbnTrainOptions& options) {
  return torch::optim::AdamW(parameters, torch::optim::AdamWOptions(options.lr)
                                             .betas({options.adam_beta1, options.adam_beta2})
                                             .weight_decay(options.weight_decay));
}

DbnTrainer::DbnTrainer(const data::DatasetCache& cache, const dbn::DbnConfig& config, const DbnTrainOptions& options)
    : cache_(fitting_cache(cache, config)),
      options_(options),
      data_(training_data_of(cache)),
      split_(training_split(cache)),
      sampler_(cache, split_, trainable_counts(cache, split_, config.max_dancers)),
      validation_(validation_batches(cache, sampler_.counts(), options.validation_windows, options.batch)),
      model_(on_device(dbn::DanceBeatNavigator(config), options.device)),
      optimizer_(dbn_optimizer(model_->parameters(), options)) {
  model_->train();
}

DbnTrainer::TrajectoryBatch DbnTrainer::trajectories(const std::string& split,
                                                     const std::vector<int64_t>& windows) const {
  const data::WindowBatch batch = cache_.batch(split, windows);
  const auto root = [](const torch::Tensor& motion) {
    return motion.narrow(-1, motion::kTrajectoryBegin, 2).contiguous();
  };
  const auto& device = options_.device;
  return {on_device(root(data_.normalizer.normalize(batch.motion)), device), on_device(root(batch.motion), device),
          on_device(batch.music, device), on_device(batch.present, device)};
}

double DbnTrainer::learning_rate(int64_t step) const {
  const auto milestone = static_cast<int64_t>(std::llround(options_.lr_milestone * static_cast<double>(options_.total_steps)));
  return options_.lr * (step >= milestone ? options_.lr_decay : 1.0);
}

LossTerms DbnTrainer::train_step(const StepContext& context) {
  const auto& config = model_->config();
  const auto shard = context.shard(options_.batch);
  const TrajectoryBatch batch = trajectories(split_, shard.rows(sampler_.draw(context.rng, options_.batch)));
  const int64_t latest_start = batch.normalized.size(2) - config.window - config.step;
  const int64_t start = std::uniform_int_distribution<int64_t>(0, latest_start)(context.rng);
  for (auto& group : optimizer_.param_groups())
    static_cast<torch::optim::AdamWOptions&>(group.options()).lr(learning_rate(context.step));
  optimizer_.zero_grad();
  const model::ShardScope scope(shard);
  dbn::DbnWindow window = dbn::window_at(batch.normalized, batch.music, start, config, batch.present);
  if (options_.input_noise > 0) {
    const auto& trajectories = window.trajectories;
    window.trajectories = trajectories + options_.input_noise * shard.randn(trajectories.sizes().slice(1).vec(),
                                                                            trajectories.options());
  }
  const dbn::DbnLoss loss = dbn::dbn_loss(model_, window);
  loss.total.backward();
  context.average_gradients();
  clip_gradients(model_->parameters(), options_.clip_grad_norm);
  optimizer_.step();
  return loss.terms();
}

LossTerms DbnTrainer::validate() {
  if (validation_.empty()) return {};
  torch::NoGradGuard no_grad;
  model_->eval();
  const auto& config = model_->config();
  ValidationTotals totals;
  for (const auto& windows : validation_) {
    const TrajectoryBatch batch = trajectories("val", windows);
    const auto loss = dbn::dbn_loss(model_, dbn::window_at(batch.normalized, batch.music, 0, config, batch.present));
    totals.windows += static_cast<double>(batch.normalized.size(0));
    totals.loss += loss.total.item<double>() * static_cast<double>(batch.normalized.size(0));
    // Each window's real dancers alone (they come first, data/cache.h): padding would count in
    // the errors and the spacing otherwise.
    for (const auto& group : windows_by_real_count(batch.present)) {
      const int64_t real = group.first;
      const torch::Tensor& indices = group.second;
      const auto real_of = [&](const torch::Tensor& x) { return x.index_select(0, indices).narrow(1, 0, real); };
      add_roll_out_metrics(model_, data_.normalizer, options_.close_distance, real_of(batch.normalized),
                           real_of(batch.metres), batch.music.index_select(0, indices), totals);
    }
  }
  model_->train();
  return totals.terms();
}

void DbnTrainer::save(torch::serialize::OutputArchive& archive) const {
  dbn::save_dbn(archive, model_);
  torch::serialize::OutputArchive optimizer;
  optimizer_.save(optimizer);
  archive.write("optimizer", optimizer);
  data_.save(archive);
}

void DbnTrainer::load(torch::serialize::InputArchive& archive) {
  const auto stored = dbn::load_dbn(archive);
  model::require_same_config(stored->config(), model_->config(), "DBN");
  data_.require_same(model::TrainingData::load(archive));
  copy_weights(*stored, *model_);
  torch::serialize::InputArchive optimizer;
  archive.read("optimizer", optimizer);
  optimizer_.load(optimizer);
}

nlohmann::json DbnTrainer::describe() const {
  return run_description("dbn", model::config_json(model_->config()), cache_, split_, sampler_, validation_.size(),
                         {{"batch", options_.batch},
                          {"total_steps", options_.total_steps},
                          {"lr_milestone", options_.lr_milestone},
                          {"lr_decay", options_.lr_decay},
                          {"clip_grad_norm", options_.clip_grad_norm},
                          {"input_noise", options_.input_noise}});
}

dbn::TrainedDbn load_trained_dbn(const std::string& checkpoint_path) {
  return model::load_checkpoint(checkpoint_path, kDbnRunFormat, [](torch::serialize::InputArchive& archive) {
    auto navigator = dbn::load_dbn(archive);
    navigator->eval();
    return dbn::TrainedDbn{navigator, model::TrainingData::load(archive), model::read_int(archive, "run.step")};
  });
}

}  // namespace troupe::train
