#include "train/motion_trainer.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "model/tcdiff/checkpoint.h"

namespace troupe::train {
namespace {

// The config with the cache's window, after checking the music widths agree.
tcdiff::TcdiffConfig fitted_config(tcdiff::TcdiffConfig config, const data::DatasetCache& cache) {
  const auto& options = cache.manifest().options;
  const int64_t music = data::music_dim(options.features);
  if (config.music_dim != music)
    throw Error("the motion config expects " + std::to_string(config.music_dim) + "-d music but the dataset cache has " +
                std::to_string(music) + "-d features: prepare the cache with the features the config was made for");
  config.window = options.window;
  return config;
}

// Paper fusion is built for one count; count-agnostic fusion takes every count it serves.
std::vector<int64_t> counts_to_train(const tcdiff::TcdiffConfig& config, const data::DatasetCache& cache,
                                     const std::string& split, const std::vector<int64_t>& only) {
  if (config.fusion == tcdiff::FusionMode::kCountAgnostic) return trainable_counts(cache, split, config.max_dancers, only);
  if (cache.windows_with_dancers(split, config.dancers).empty())
    throw Error("the paper-fusion model is built for " + std::to_string(config.dancers) +
                " dancers but the dataset cache has no such windows: choose one of its counts with --dancers, or "
                "use --fusion count-agnostic");
  return {config.dancers};
}

AdanOptions adan_with_lr(double lr) {
  AdanOptions options;
  options.lr = lr;
  return options;
}

LossTerms terms_of(const diffusion::MotionLosses& l) {
  return {{"loss", l.total.item<double>()},
          {"simple", l.simple.item<double>()},
          {"vel", l.velocity.item<double>()},
          {"rfk", l.rfk.item<double>()},
          {"contact", l.contact.item<double>()}};
}

}  // namespace

MotionTrainOptions motion_train_defaults(const std::string& preset) {
  MotionTrainOptions options;
  if (preset == "paper") return options;
  options.lr = preset == "tiny" ? 1e-3 : 4e-4;
  options.ema_beta = 0.999;
  return options;
}

MotionTrainer::MotionTrainer(const data::DatasetCache& cache, const tcdiff::TcdiffConfig& config,
                             const MotionTrainOptions& options)
    : cache_(cache),
      options_(options),
      data_(training_data_of(cache)),
      split_(training_split(cache)),
      model_(on_device(tcdiff::Denoiser(fitted_config(config, cache)), options.device)),
      diffusion_(model_, data_.normalizer),
      sampler_(cache, split_, counts_to_train(model_->config(), cache, split_, options.dancers)),
      validation_(validation_batches(cache, sampler_.counts(), options.validation_windows, options.batch)),
      optimizer_(model_->parameters(), adan_with_lr(options.lr)),
      ema_(*model_, options.ema_beta) {
  model_->train();
}

diffusion::MotionLosses MotionTrainer::losses(const std::string& split, const std::vector<int64_t>& windows) {
  const data::WindowBatch batch = cache_.batch(split, windows);
  const auto& device = options_.device;
  return diffusion_.training_losses(on_device(data_.normalizer.normalize(batch.motion), device),
                                    on_device(batch.music, device), on_device(batch.present, device));
}

double MotionTrainer::learning_rate(int64_t step) const {
  if (options_.lr_final >= 1.0 || options_.total_steps <= 0) return options_.lr;
  const double progress = std::min(1.0, static_cast<double>(step) / static_cast<double>(options_.total_steps));
  const double cosine = 0.5 * (1.0 + std::cos(M_PI * progress));
  return options_.lr * (options_.lr_final + (1.0 - options_.lr_final) * cosine);
}

void MotionTrainer::use_normalizer(const motion::Normalizer& normalizer) {
  data_.normalizer = normalizer;
  diffusion_ = diffusion::TrajectoryDiffusion(model_, normalizer);
}

void MotionTrainer::start_from(const tcdiff::TrainedMotion& weights) {
  model::require_same_config(weights.model->config(), model_->config(), "motion");
  const model::TrainingData& d = weights.data;
  if (d.features != data_.features || d.window != data_.window || d.pad_to != data_.pad_to)
    throw Error("the initial weights were trained on windows of other music features, length or padding than this "
                "dataset cache's: prepare the cache with the options they were trained with");
  copy_weights(*weights.model, *model_);
  ema_ = Ema(*model_, options_.ema_beta);
  // The weights read motion in their own normalized units: keep them, whatever this cache's are.
  use_normalizer(d.normalizer);
}

LossTerms MotionTrainer::train_step(const StepContext& context) {
  const auto shard = context.shard(options_.batch);
  const auto windows = shard.rows(sampler_.draw(context.rng, options_.batch));
  optimizer_.set_learning_rate(learning_rate(context.step));
  optimizer_.zero_grad();
  const model::ShardScope scope(shard);
  const diffusion::MotionLosses loss = losses(split_, windows);
  loss.total.backward();
  context.average_gradients();
  clip_gradients(model_->parameters(), options_.clip_grad_norm);
  optimizer_.step();
  const double k = static_cast<double>(context.step);
  ema_.update(*model_, std::min(options_.ema_beta, (1.0 + k) / (10.0 + k)));
  return terms_of(loss);
}

LossTerms MotionTrainer::validate() {
  if (validation_.empty()) return {};
  torch::NoGradGuard no_grad;
  model_->eval();
  std::vector<LossTerms> per_batch;
  for (const auto& windows : validation_) per_batch.push_back(terms_of(losses("val", windows)));
  model_->train();
  return mean_terms(per_batch);
}

tcdiff::Denoiser MotionTrainer::averaged_model() const {
  tcdiff::Denoiser averaged(model_->config());
  ema_.copy_to(*averaged);
  averaged->eval();
  return averaged;
}

void MotionTrainer::save(torch::serialize::OutputArchive& archive) const {
  tcdiff::save_denoiser(archive, model_);
  ema_.save(archive);
  optimizer_.save(archive);
  data_.save(archive);
}

void MotionTrainer::load(torch::serialize::InputArchive& archive) {
  const auto stored = tcdiff::load_denoiser(archive);
  model::require_same_config(stored->config(), model_->config(), "motion");
  const model::TrainingData stored_data = model::TrainingData::load(archive);
  data_.require_same(stored_data);
  use_normalizer(stored_data.normalizer);  // a fine-tuning run's normalizer is its initial weights'
  copy_weights(*stored, *model_);
  ema_.load(archive);
  optimizer_.load(archive);
}

nlohmann::json MotionTrainer::describe() const {
  auto description = run_description("motion", model::config_json(model_->config()), cache_, split_, sampler_,
                                     validation_.size(),
                                     {{"batch", options_.batch},
                                      {"lr", options_.lr},
                                      {"lr_final", options_.lr_final},
                                      {"ema_beta", options_.ema_beta},
                                      {"clip_grad_norm", options_.clip_grad_norm},
                                      {"init", options_.init}});
  description["fusion"] = tcdiff::fusion_mode_name(model_->config().fusion);
  return description;
}

tcdiff::TrainedMotion load_trained_motion(const std::string& checkpoint_path) {
  return model::load_checkpoint(checkpoint_path, kMotionRunFormat, [](torch::serialize::InputArchive& archive) {
    auto denoiser = tcdiff::load_denoiser(archive);
    Ema averaged(*denoiser, 0.0);
    averaged.load(archive);
    averaged.copy_to(*denoiser);
    denoiser->eval();
    return tcdiff::TrainedMotion{denoiser, model::TrainingData::load(archive), model::read_int(archive, "run.step")};
  });
}

}  // namespace troupe::train
