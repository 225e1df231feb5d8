// Denoiser speed at the official layout's size: one forward pass, one guided step, a whole guided DDIM sample
// (small and paper configs, fp32 and bf16) and one training step; and the machine's fp32 and
// bf16 GEMM rates for scale. Counters: GFLOP/s from the hand FLOP count (model/tcdiff/flops.h).
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <filesystem>
#include <map>
#include <tuple>
#include <random>

#include "data/prepare.h"
#include "diffusion/precision.h"
#include "diffusion/trajectory_diffusion.h"
#include "model/tcdiff/flops.h"
#include "synth/dataset.h"
#include "steady_state.h"
#include "train/motion_trainer.h"

namespace {
using namespace troupe;

// The official layout's size: C = 5 dancers, 150 frames, the 438-d features packed to 876.
tcdiff::TcdiffConfig official_size(const std::string& preset) {
  auto c = tcdiff::tcdiff_preset(preset);
  c.dancers = 5;
  c.window = 150;
  c.music_dim = 876;
  return c;
}

// An (n x 512) x (512 x 512) product on range(1) threads: the machine's rate, the scale for the
// model's GFLOP/s (model FLOPs utilisation = model GFLOP/s / this, at the same threads).
void BM_Gemm(benchmark::State& state, torch::Dtype dtype) {
  const int previous_threads = torch::get_num_threads();
  torch::set_num_threads(static_cast<int>(state.range(1)));
  const int64_t n = state.range(0);
  const auto a = torch::randn({n, 512}).to(dtype), b = torch::randn({512, 512}).to(dtype);
  for (auto _ : state) benchmark::DoNotOptimize(torch::matmul(a, b));
  state.counters["GFLOP/s"] = benchmark::Counter(2.0 * n * 512 * 512, benchmark::Counter::kIsIterationInvariantRate,
                                                 benchmark::Counter::kIs1000);
  torch::set_num_threads(previous_threads);
}
BENCHMARK_CAPTURE(BM_Gemm, fp32, torch::kFloat32)->ArgsProduct({{750}, {1, 2}})->ArgNames({"n", "threads"})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Gemm, bf16, torch::kBFloat16)->ArgsProduct({{750}, {1, 2}})->ArgNames({"n", "threads"})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_DenoiserForwardPaper(benchmark::State& state) {
  torch::manual_seed(0);
  const auto config = official_size("paper");
  tcdiff::Denoiser model(config);
  model->eval();
  torch::NoGradGuard no_grad;
  const auto x = torch::randn({1, 5, 150, 151}), music = torch::randn({1, 150, 876});
  const auto t = torch::tensor({500}, torch::kLong), keep = torch::tensor({true});
  for (auto _ : state) benchmark::DoNotOptimize(model(x, music, t, keep));
  state.counters["GFLOP/s"] = benchmark::Counter(tcdiff::denoiser_forward_flops(config, 5).at("total"),
                                                 benchmark::Counter::kIsIterationInvariantRate,
                                                 benchmark::Counter::kIs1000);
}
BENCHMARK(BM_DenoiserForwardPaper)->Unit(benchmark::kMillisecond)->UseRealTime();

// One step of a guided sample: both branches in one forward, the music encoded beforehand, in
// the denoiser that step runs (bf16: the copy every step but the last uses).
void BM_GuidedForwardPaper(benchmark::State& state, diffusion::Precision precision) {
  torch::manual_seed(0);
  const auto config = official_size("paper");
  motion::Normalizer normalizer = motion::Normalizer::fit(torch::randn({16, 151}));
  tcdiff::Denoiser model(config);
  model->eval();
  diffusion::TrajectoryDiffusion diffusion(model, normalizer);
  auto denoiser = diffusion::denoiser_in(model, precision);
  torch::NoGradGuard no_grad;
  const auto music = diffusion.encode_for_guidance(denoiser, torch::randn({1, 150, 876}));
  const auto x = torch::randn({1, 5, 150, 151});
  for (auto _ : state) benchmark::DoNotOptimize(diffusion.guided_x0(denoiser, x, music, 500, 2.0));
}
BENCHMARK_CAPTURE(BM_GuidedForwardPaper, fp32, diffusion::Precision::kFp32)
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK_CAPTURE(BM_GuidedForwardPaper, bf16, diffusion::Precision::kBf16)
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

void BM_GuidedSample50(benchmark::State& state, const std::string& preset, diffusion::Precision precision) {
  torch::manual_seed(0);
  const auto config = official_size(preset);
  motion::Normalizer normalizer = motion::Normalizer::fit(torch::randn({16, 151}));
  tcdiff::Denoiser model(config);
  model->eval();
  diffusion::TrajectoryDiffusion diffusion(model, normalizer, precision);
  const auto music = torch::randn({1, 150, 876}), trajectory = torch::rand({1, 5, 150, 2}) * 2 - 1;
  for (auto _ : state) benchmark::DoNotOptimize(diffusion.sample(music, trajectory, {50, 1.0}, 2.0));
}
BENCHMARK_CAPTURE(BM_GuidedSample50, small, std::string("small"), diffusion::Precision::kFp32)
    ->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);
BENCHMARK_CAPTURE(BM_GuidedSample50, small_bf16, std::string("small"), diffusion::Precision::kBf16)
    ->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);
BENCHMARK_CAPTURE(BM_GuidedSample50, paper, std::string("paper"), diffusion::Precision::kFp32)
    ->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);
BENCHMARK_CAPTURE(BM_GuidedSample50, paper_bf16, std::string("paper"), diffusion::Precision::kBf16)
    ->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

// A one-sequence Troupe-Synth cache of `dancers` dancers and `window`-frame windows, made once
// per layout in a temporary folder.
std::string synth_cache(int64_t dancers, int64_t window, audio::FeatureSet features) {
  static std::map<std::tuple<int64_t, int64_t, audio::FeatureSet>, std::string> made;
  const auto key = std::make_tuple(dancers, window, features);
  if (made.count(key) == 0) {
    const auto root = std::filesystem::temp_directory_path() /
                      ("troupe_bench_tcdiff_train_" + std::to_string(dancers) + "_" + std::to_string(window) + "_" +
                       std::to_string(static_cast<int>(features)));
    std::filesystem::remove_all(root);
    synth::SynthOptions synth;
    synth.sequences = 1;
    synth.dancer_counts = {static_cast<int>(dancers)};
    synth.seconds = 6;
    synth::write_synth_dataset((root / "data").string(), synth);
    data::PrepareOptions prepare;
    prepare.cache.window = window;
    prepare.cache.features = features;
    data::prepare_dataset((root / "data").string(), (root / "cache").string(), prepare);
    made[key] = (root / "cache").string();
  }
  return made.at(key);
}

// Steps of `trainer` once the heap has stopped growing (steady_state.h; measured at the paper
// size: step 2 still touched 1.2 GB of new pages, step 3 almost none). Counter: the model's
// GFLOP/s, a training step counted as three forward passes (the backward pass is two).
void time_train_steps(benchmark::State& state, train::MotionTrainer& trainer, int64_t batch, int64_t dancers) {
  std::mt19937_64 rng(0);
  int64_t step = 0;
  const train::World one_process;
  train::GradientSync gradients(one_process, trainer.parameters());
  const auto train_step = [&] { return trainer.train_step({step++, rng, one_process, gradients}); };
  state.counters["warm-up steps"] = troupe::bench::warm_up_until_the_heap_is_steady(train_step);
  for (auto _ : state) benchmark::DoNotOptimize(train_step());
  const double flops = 3.0 * static_cast<double>(batch) *
                       tcdiff::denoiser_forward_flops(trainer.model()->config(), dancers).at("total");
  state.counters["GFLOP/s"] =
      benchmark::Counter(flops, benchmark::Counter::kIsIterationInvariantRate, benchmark::Counter::kIs1000);
}

// One step of `troupe train motion` at the paper config, batch 4, on the official layout's
// windows (5 dancers, 150 frames, bailando438 music packed to 876-d): the trainer's own step
// (forward, all four losses, backward, Adan, EMA update).
void BM_TrainStepPaper(benchmark::State& state) {
  torch::manual_seed(0);
  const auto cache = data::DatasetCache::open(synth_cache(5, 150, audio::FeatureSet::kBailando438));
  auto options = train::motion_train_defaults("paper");
  options.batch = 4;
  train::MotionTrainer trainer(cache, official_size("paper"), options);
  time_train_steps(state, trainer, options.batch, 5);
}
BENCHMARK(BM_TrainStepPaper)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(2);

// One step of the bundled model's training (scripts/train_bundled_model.sh): the small
// count-agnostic denoiser, batch 8 of 120-frame windows with edge35 music, here 4 dancers (the
// middle of its 2-6), on range(0) threads (the script's run uses 1).
void BM_TrainStepBundled(benchmark::State& state) {
  const int previous_threads = torch::get_num_threads();
  torch::set_num_threads(static_cast<int>(state.range(0)));
  torch::manual_seed(0);
  const auto cache = data::DatasetCache::open(synth_cache(4, 120, audio::FeatureSet::kEdge35));
  auto config = tcdiff::tcdiff_preset("small");
  config.fusion = tcdiff::FusionMode::kCountAgnostic;
  auto options = train::motion_train_defaults("small");
  options.batch = 8;
  train::MotionTrainer trainer(cache, config, options);
  time_train_steps(state, trainer, options.batch, 4);
  torch::set_num_threads(previous_threads);
}
BENCHMARK(BM_TrainStepBundled)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)->UseRealTime()
    ->MinTime(5.0);

}  // namespace

int main(int argc, char** argv) {
  torch::set_num_threads(2);  // the project's build machine has 2 cores
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
