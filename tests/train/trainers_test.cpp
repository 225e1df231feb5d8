// The two trainers on tiny caches: the DBN overfits a clip, the denoiser's loss falls, a resumed
// run equals an uninterrupted one, run checkpoints hold everything generation needs, and the
// errors a user can cause are clear.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>

#include "common/error_of.h"
#include "../dataset/dataset_test_util.h"
#include "data/prepare.h"
#include "model/dbn/checkpoint.h"
#include "train/dbn_trainer.h"
#include "train/motion_trainer.h"

namespace troupe::train {
namespace {

using testing::TempDir;
namespace fs = std::filesystem;

using testing::error_of;

void expect_contains(const std::string& text, const std::string& part) {
  EXPECT_NE(text.find(part), std::string::npos) << "'" << part << "' not in: " << text;
}

void expect_same_weights(const torch::nn::Module& a, const torch::nn::Module& b) {
  const auto pa = a.parameters(), pb = b.parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::allclose(pa[i], pb[i], 0.0, 1e-7)) << i;
}

// Two caches made once for the whole program (music features cost ~50 ms a window):
//   clip:  one 2-dancer sequence of 1 s, a single 30-frame window, no split lists ("all");
//   mixed: train 2 dancers (2 s) + 3 dancers (1.5 s), val 2 dancers (1.5 s); windows of 30;
//   padded: mixed prepared with pad_to 3 (every window holds 3 dancers, the 2-dancer ones one
//           masked copy).
class Caches : public ::testing::Environment {
 public:
  void SetUp() override {
    torch::set_num_threads(1);  // OpenMP spinning on shared cores is far slower than one thread
    testing::write_sequence(data_ / "clip", "c1", 2, 30, 0.0);
    testing::write_sequence(data_ / "mixed", "s1", 2, 60, 0.0);
    testing::write_sequence(data_ / "mixed", "s2", 3, 45, 1.0);
    testing::write_sequence(data_ / "mixed", "s3", 2, 45, 2.0);
    testing::write_split(data_ / "mixed", "train", {"s1", "s2"});
    testing::write_split(data_ / "mixed", "val", {"s3"});
    data::PrepareOptions options;
    options.cache.window = 30;
    options.cache.stride = 15;
    for (const std::string name : {"clip", "mixed"})
      data::prepare_dataset((data_ / name).string(), (data_ / (name + ".cache")).string(), options);
    options.cache.pad_to = 3;
    data::prepare_dataset((data_ / "mixed").string(), (data_ / "padded.cache").string(), options);
  }
  static std::string cache(const std::string& name) { return (data_ / (name + ".cache")).string(); }

 private:
  static inline TempDir data_{"train_caches"};
};
const auto* const kCaches = ::testing::AddGlobalTestEnvironment(new Caches);

dbn::DbnConfig tiny_dbn() { return dbn::DbnConfig::tiny(); }

tcdiff::TcdiffConfig tiny_motion(tcdiff::FusionMode fusion, int64_t dancers = 2) {
  auto config = tcdiff::tcdiff_preset("tiny");
  config.fusion = fusion;
  config.dancers = dancers;
  return config;
}

LoopOptions loop_in(const std::string& out, int64_t steps) {
  LoopOptions options;
  options.out_dir = out;
  options.steps = steps;
  options.log_every = 2;
  options.checkpoint_every = 1000;
  options.validate_every = 0;
  options.seed = 11;
  return options;
}

TEST(DbnTrainer, OverfitsOneClip) {
  const auto cache = data::DatasetCache::open(Caches::cache("clip"));
  DbnTrainOptions options;
  options.batch = 4;
  options.total_steps = 300;
  options.lr_milestone = 1.0;  // no decay in so short a run
  DbnTrainer trainer(cache, tiny_dbn(), options);
  std::vector<double> losses;
  TempDir out("dbn_overfit");
  auto loop = loop_in(out.str(), options.total_steps);
  loop.progress = [&](int64_t, int64_t, const LossTerms& terms) { losses.push_back(terms.front().second); };
  const LoopResult result = run_training(trainer, loop);
  ASSERT_EQ(losses.size(), 300u);
  const auto mean = [&](size_t from) { return std::accumulate(losses.begin() + from, losses.begin() + from + 10, 0.0) / 10; };
  EXPECT_LT(mean(290), mean(0) / 10) << "first " << mean(0) << ", last " << mean(290);
  std::printf("DBN tiny: %.2f ms/step, loss %.4f -> %.4f\n", 1e3 * result.seconds_per_step, mean(0), mean(290));
}

TEST(MotionTrainer, LossFallsOnOneBatch) {
  const auto cache = data::DatasetCache::open(Caches::cache("clip"));
  auto options = motion_train_defaults("tiny");
  options.batch = 2;
  MotionTrainer trainer(cache, tiny_motion(tcdiff::FusionMode::kPaper), options);
  const auto batch = cache.batch("all", {0, 0});
  const auto x0 = cache.normalizer().normalize(batch.motion);
  diffusion::TrajectoryDiffusion fixed(trainer.model(), cache.normalizer());
  const auto fixed_loss = [&] {  // the same t, noise and music dropout every time
    torch::NoGradGuard no_grad;
    trainer.model()->eval();
    torch::manual_seed(0);
    const double loss = fixed.training_losses(x0.repeat({8, 1, 1, 1}), batch.music.repeat({8, 1, 1})).total.item<double>();
    trainer.model()->train();
    return loss;
  };
  const double before = fixed_loss();
  TempDir out("motion_fall");
  const LoopResult result = run_training(trainer, loop_in(out.str(), 60));
  const double after = fixed_loss();
  EXPECT_LT(after, 0.7 * before) << before << " -> " << after;
  std::printf("motion tiny: %.2f ms/step, fixed loss %.4f -> %.4f\n", 1e3 * result.seconds_per_step, before, after);
}

// N steps straight == N/2 steps, then a resume for the other N/2. Every trainer starts from
// the same initial weights, as the CLI's do (it seeds torch before building the model).
template <class MakeTrainer, class Compare>
void expect_resume_matches(const std::string& tag, MakeTrainer make_unseeded, Compare compare) {
  const auto make = [&] {
    torch::manual_seed(1);
    return make_unseeded();
  };
  TempDir straight_dir(tag + "_straight"), split_dir(tag + "_split");
  auto straight = make();
  run_training(*straight, loop_in(straight_dir.str(), 6));
  {
    auto first_half = make();
    run_training(*first_half, loop_in(split_dir.str(), 3));
  }
  auto resumed = make();
  auto options = loop_in(split_dir.str(), 6);
  options.resume = true;
  options.seed = 999;  // ignored: the run keeps its own seed
  const LoopResult result = run_training(*resumed, options);
  EXPECT_EQ(result.first_step, 3);
  compare(*straight, *resumed);
  // The logs agree on the intervals both runs logged whole (the first half also logged its
  // last step, 3, so its interval 3-4 is shorter).
  const auto logged_losses = [](const std::string& dir) {
    std::map<int64_t, double> losses;
    std::ifstream in(fs::path(dir) / "train_log.jsonl");
    for (std::string line; std::getline(in, line);) {
      const auto j = nlohmann::json::parse(line);
      losses[j.at("step")] = j.at("loss");
    }
    return losses;
  };
  const auto straight_log = logged_losses(straight_dir.str()), split_log = logged_losses(split_dir.str());
  for (const int64_t step : {2, 6}) EXPECT_DOUBLE_EQ(split_log.at(step), straight_log.at(step)) << step;
}

TEST(DbnTrainer, ResumedRunEqualsUninterruptedRun) {
  const auto cache = data::DatasetCache::open(Caches::cache("mixed"));
  DbnTrainOptions options;
  options.batch = 3;
  options.total_steps = 6;  // the LR milestone (step 3) falls at the resume point
  expect_resume_matches(
      "dbn_resume", [&] { return std::make_unique<DbnTrainer>(cache, tiny_dbn(), options); },
      [](DbnTrainer& a, DbnTrainer& b) { expect_same_weights(*a.model(), *b.model()); });
}

TEST(MotionTrainer, ResumedCountAgnosticRunEqualsUninterruptedRun) {
  const auto cache = data::DatasetCache::open(Caches::cache("mixed"));
  auto options = motion_train_defaults("tiny");
  options.batch = 2;
  expect_resume_matches(
      "motion_resume",
      [&] { return std::make_unique<MotionTrainer>(cache, tiny_motion(tcdiff::FusionMode::kCountAgnostic), options); },
      [](MotionTrainer& a, MotionTrainer& b) {
        expect_same_weights(*a.model(), *b.model());
        expect_same_weights(*a.averaged_model(), *b.averaged_model());
      });
}

// Fine-tuning: the trainer starts from the given weights (live and averaged), keeps their
// normalizer through training, saving and resuming, and refuses weights of another config or data shape.
TEST(MotionTrainer, FineTuningStartsFromTheGivenWeightsAndKeepsTheirNormalizer) {
  const auto cache = data::DatasetCache::open(Caches::cache("mixed"));
  const auto clip = data::DatasetCache::open(Caches::cache("clip"));
  auto options = motion_train_defaults("tiny");
  options.batch = 2;
  const auto config = tiny_motion(tcdiff::FusionMode::kCountAgnostic);
  TempDir first("finetune_first");
  torch::manual_seed(1);
  MotionTrainer pretrained(cache, config, options);
  run_training(pretrained, loop_in(first.str(), 2));
  tcdiff::TrainedMotion weights = load_trained_motion(checkpoint_path(first.str()));
  weights.data.normalizer = clip.normalizer();  // as if trained on other data

  torch::manual_seed(2);  // other initial weights, replaced by start_from
  MotionTrainer tuned(cache, config, options);
  tuned.start_from(weights);
  expect_same_weights(*tuned.model(), *weights.model);
  expect_same_weights(*tuned.averaged_model(), *weights.model);
  TempDir out("finetune_run");
  run_training(tuned, loop_in(out.str(), 2));
  const auto frames = torch::rand({5, 151}, torch::kFloat64);
  const auto clip_normalized = clip.normalizer().normalize(frames);
  ASSERT_FALSE(torch::equal(clip_normalized, cache.normalizer().normalize(frames))) << "the two caches must differ";
  EXPECT_TRUE(torch::equal(load_trained_motion(checkpoint_path(out.str())).data.normalizer.normalize(frames), clip_normalized));
  // A resumed run (without start_from) reads the normalizer back from its checkpoint.
  MotionTrainer resumed(cache, config, options);
  auto loop = loop_in(out.str(), 3);
  loop.resume = true;
  run_training(resumed, loop);
  EXPECT_TRUE(torch::equal(load_trained_motion(checkpoint_path(out.str())).data.normalizer.normalize(frames), clip_normalized));

  tcdiff::TrainedMotion padded = weights;
  padded.data.pad_to = 3;
  expect_contains(error_of([&] { tuned.start_from(padded); }), "other music features, length or padding");
  MotionTrainer paper(cache, tiny_motion(tcdiff::FusionMode::kPaper), options);
  expect_contains(error_of([&] { paper.start_from(weights); }), "another motion config");
}

TEST(MotionTrainer, CosineAnnealingFallsFromTheRateToItsFinalFraction) {
  const auto cache = data::DatasetCache::open(Caches::cache("mixed"));
  auto options = motion_train_defaults("tiny");
  options.batch = 2;
  options.lr = 1e-3;
  MotionTrainer constant(cache, tiny_motion(tcdiff::FusionMode::kCountAgnostic), options);
  EXPECT_DOUBLE_EQ(constant.learning_rate(0), 1e-3);
  EXPECT_DOUBLE_EQ(constant.learning_rate(7), 1e-3);
  options.lr_final = 0.1;
  options.total_steps = 10;
  MotionTrainer annealed(cache, tiny_motion(tcdiff::FusionMode::kCountAgnostic), options);
  EXPECT_DOUBLE_EQ(annealed.learning_rate(0), 1e-3);
  EXPECT_NEAR(annealed.learning_rate(5), 1e-3 * (0.1 + 0.9 * 0.5), 1e-15);  // half way down the cosine
  EXPECT_NEAR(annealed.learning_rate(10), 1e-4, 1e-15);
  EXPECT_GT(annealed.learning_rate(2), annealed.learning_rate(3));
  // The run's log records the rate each step trained with.
  TempDir out("anneal_log");
  run_training(annealed, loop_in(out.str(), 10));
  std::ifstream in(fs::path(out.str()) / "train_log.jsonl");
  std::map<int64_t, double> logged;
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j.contains("lr")) logged[j.at("step")] = j.at("lr");
  }
  ASSERT_FALSE(logged.empty());
  for (const auto& [step, lr] : logged) EXPECT_DOUBLE_EQ(lr, annealed.learning_rate(step - 1)) << step;
}

TEST(RunCheckpoint, HoldsModelNormalizerAndDataForGeneration) {
  const auto cache = data::DatasetCache::open(Caches::cache("mixed"));
  auto options = motion_train_defaults("tiny");
  options.batch = 2;
  MotionTrainer trainer(cache, tiny_motion(tcdiff::FusionMode::kCountAgnostic), options);
  TempDir out("run_ckpt");
  auto loop = loop_in(out.str(), 2);
  loop.validate_every = 2;
  const LoopResult result = run_training(trainer, loop);
  EXPECT_FALSE(result.last_validation.empty()) << "the mixed cache has a val split";

  const tcdiff::TrainedMotion trained = load_trained_motion(checkpoint_path(out.str()));
  EXPECT_EQ(trained.steps, 2);
  EXPECT_EQ(trained.model->config().fusion, tcdiff::FusionMode::kCountAgnostic);
  EXPECT_EQ(trained.model->config().window, 30) << "the cache's window";
  expect_same_weights(*trained.model, *trainer.averaged_model());
  EXPECT_EQ(trained.data.fingerprint, cache.manifest().fingerprint);
  EXPECT_EQ(trained.data.window, 30);
  EXPECT_EQ(trained.data.pad_to, 0);
  EXPECT_EQ(trained.data.features, audio::FeatureSet::kEdge35);
  const auto frames = torch::rand({5, 151}, torch::kFloat64);
  EXPECT_TRUE(torch::equal(trained.data.normalizer.normalize(frames), cache.normalizer().normalize(frames)));
  EXPECT_TRUE(fs::exists(fs::path(out.str()) / "config.json"));

  // The DBN run: same for its checkpoint, with its validation metrics in metres.
  DbnTrainOptions dbn_options;
  dbn_options.batch = 2;
  DbnTrainer dbn_trainer(cache, tiny_dbn(), dbn_options);
  TempDir dbn_out("run_ckpt_dbn");
  loop.out_dir = dbn_out.str();
  const LoopResult dbn_result = run_training(dbn_trainer, loop);
  std::vector<std::string> names;
  for (const auto& [name, value] : dbn_result.last_validation) names.push_back(name);
  EXPECT_EQ(names, (std::vector<std::string>{"loss", "ade_m", "fde_m", "still_ade_m", "still_fde_m", "min_distance_m",
                                             "close_fraction"}));
  const dbn::TrainedDbn trained_dbn = load_trained_dbn(checkpoint_path(dbn_out.str()));
  EXPECT_EQ(model::config_difference(model::config_values(trained_dbn.model->config()), model::config_values(tiny_dbn())), "");
  expect_same_weights(*trained_dbn.model, *dbn_trainer.model());
}

double term(const LossTerms& terms, const std::string& name) {
  for (const auto& [n, value] : terms)
    if (n == name) return value;
  ADD_FAILURE() << "no validation term " << name;
  return 0;
}

// The validation of a tiny DBN freshly initialised from `seed` (batch 2).
LossTerms fresh_validation(const data::DatasetCache& cache, uint64_t seed) {
  DbnTrainOptions options;
  options.batch = 2;
  torch::manual_seed(seed);
  DbnTrainer trainer(cache, tiny_dbn(), options);
  return trainer.validate();
}

// The held-still baseline (the last seed frame repeated) scores the data, not the model: two
// differently initialised DBNs get the same baseline and different roll-out errors.
TEST(DbnTrainer, HeldStillBaselineDependsOnTheDataAlone) {
  const auto cache = data::DatasetCache::open(Caches::cache("mixed"));
  const LossTerms a = fresh_validation(cache, 1), b = fresh_validation(cache, 2);
  EXPECT_GT(term(a, "still_ade_m"), 0.0) << "Troupe-Synth dancers move";
  EXPECT_GT(term(a, "still_fde_m"), term(a, "still_ade_m")) << "the error of a held position grows with time";
  EXPECT_EQ(term(a, "still_ade_m"), term(b, "still_ade_m"));
  EXPECT_EQ(term(a, "still_fde_m"), term(b, "still_fde_m"));
  EXPECT_NE(term(a, "ade_m"), term(b, "ade_m"));
}

// The same weights validated on the padded and the unpadded cache: the val windows hold the same
// two real dancers, so the DBN's masked loss and its roll-out metrics (the real dancers alone)
// must agree.
TEST(DbnTrainer, ValidationOnAPaddedCacheSeesOnlyTheRealDancers) {
  const auto padded = data::DatasetCache::open(Caches::cache("padded"));
  const auto plain = data::DatasetCache::open(Caches::cache("mixed"));
  EXPECT_EQ(padded.dancer_counts("val"), std::vector<int64_t>{3});
  const LossTerms a = fresh_validation(padded, 3), b = fresh_validation(plain, 3);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].first, b[i].first);
    EXPECT_NEAR(a[i].second, b[i].second, 1e-5 * (1 + std::abs(b[i].second))) << a[i].first;
  }
}

// Both networks train on a padded cache (one count: 3), their runs record the padding for
// generation, and the losses stay finite.
TEST(Trainers, TrainOnAPaddedCacheAndRecordThePadding) {
  const auto cache = data::DatasetCache::open(Caches::cache("padded"));
  DbnTrainOptions dbn_options;
  dbn_options.batch = 3;
  DbnTrainer dbn_trainer(cache, tiny_dbn(), dbn_options);
  TempDir dbn_out("padded_dbn");
  auto loop = loop_in(dbn_out.str(), 2);
  loop.validate_every = 2;
  const LoopResult dbn_result = run_training(dbn_trainer, loop);
  for (const auto& [name, value] : dbn_result.last_train) EXPECT_TRUE(std::isfinite(value)) << name;
  EXPECT_EQ(load_trained_dbn(checkpoint_path(dbn_out.str())).data.pad_to, 3);

  auto options = motion_train_defaults("tiny");
  options.batch = 3;
  MotionTrainer trainer(cache, tiny_motion(tcdiff::FusionMode::kPaper, 3), options);
  TempDir out("padded_motion");
  loop.out_dir = out.str();
  const LoopResult result = run_training(trainer, loop);
  for (const auto& [name, value] : result.last_train) EXPECT_TRUE(std::isfinite(value)) << name;
  for (const auto& [name, value] : result.last_validation) EXPECT_TRUE(std::isfinite(value)) << name;
  EXPECT_EQ(load_trained_motion(checkpoint_path(out.str())).data.pad_to, 3);
  EXPECT_EQ(load_trained_motion(checkpoint_path(out.str())).model->config().dancers, 3);
}

TEST(DbnTrainer, WindowLongerThanTheCacheIsAClearError) {
  const auto cache = data::DatasetCache::open(Caches::cache("clip"));
  const auto message = error_of([&] { DbnTrainer(cache, dbn::DbnConfig::small(), DbnTrainOptions{}); });
  expect_contains(message, "W + step = 75");
  expect_contains(message, "--window");
}

TEST(Trainers, UserErrorsAreClear) {
  const auto cache = data::DatasetCache::open(Caches::cache("clip"));
  auto wide_music = tiny_dbn();
  wide_music.music_dim = 876;
  expect_contains(error_of([&] { DbnTrainer(cache, wide_music, DbnTrainOptions{}); }), "876-d music");
  expect_contains(error_of([&] { MotionTrainer(cache, tiny_motion(tcdiff::FusionMode::kPaper, 5), {}); }),
                  "built for 5 dancers");

  TempDir out("errors");
  DbnTrainOptions options;
  options.batch = 2;
  DbnTrainer trainer(cache, tiny_dbn(), options);
  auto loop = loop_in(out.str(), 1);
  loop.resume = true;
  expect_contains(error_of([&] { run_training(trainer, loop); }), "no checkpoint to resume");
  loop.resume = false;
  run_training(trainer, loop);
  expect_contains(error_of([&] { run_training(trainer, loop); }), "pass --resume");

  auto other = tiny_dbn();
  other.hidden = 32;
  DbnTrainer other_trainer(cache, other, options);
  loop.resume = true;
  loop.steps = 2;
  const auto message = error_of([&] { run_training(other_trainer, loop); });
  expect_contains(message, checkpoint_path(out.str()));
  expect_contains(message, "another DBN config (hidden: 16 vs 32");

  const auto file = fs::path(out.str()) / "a_file";
  std::ofstream(file) << "x";
  loop.out_dir = (file / "run").string();
  loop.resume = false;
  expect_contains(error_of([&] { run_training(trainer, loop); }), "cannot create the output folder");
}

}  // namespace
}  // namespace troupe::train
