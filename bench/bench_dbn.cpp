// Dance-Beat Navigator speed: one forward, one training step at batch 128, and whole-clip
// generation, with the paper config (W = 100, step 25, 8 heads, hidden 64, M = 6) and the
// official 876-d packed music tokens, so the figures compare with the official code's
// (tcdiff_reference.md; issue "Dance-Beat Navigator", Speed).
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <thread>
#include <vector>

#include "model/dbn/generate.h"
#include "model/dbn/losses.h"
#include "steady_state.h"
#include "train/dbn_trainer.h"

namespace {
using namespace troupe::dbn;

int g_threads = static_cast<int>(std::thread::hardware_concurrency());

DbnConfig bench_config() {
  auto c = DbnConfig::paper();
  c.music_dim = 876;
  return c;
}

DanceBeatNavigator bench_model() {
  torch::set_num_threads(g_threads);
  torch::manual_seed(0);
  return DanceBeatNavigator(bench_config());
}

// One call of the model on a full window, batch 1, inference mode.
void BM_DbnForward(benchmark::State& state) {
  auto model = bench_model();
  model->eval();
  const auto& c = model->config();
  const auto dancers = state.range(0);
  const auto traj = torch::rand({1, dancers, c.window, 2}) * 2 - 1;
  const auto music = torch::randn({1, c.window + c.step, c.music_dim});
  torch::NoGradGuard no_grad;
  for (auto _ : state) benchmark::DoNotOptimize(model->forward(traj, music));
}
// This VM's speed moves by a third within minutes, and a forward takes milliseconds: ten
// repetitions, reported with their minimum (the code's speed in the machine's best minutes) and
// median beside the mean.
BENCHMARK(BM_DbnForward)
    ->Arg(2)
    ->Arg(5)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(10)
    ->ComputeStatistics("min", [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); });

// Forward, loss, backward and AdamW step on a batch of 128 windows, once the heap has stopped
// growing (steady_state.h: the first steps also pay for first-touch page faults and the
// optimizer's state).
void BM_DbnTrainStep(benchmark::State& state) {
  auto model = bench_model();
  const auto& c = model->config();
  const auto dancers = state.range(0);
  const DbnWindow batch{torch::rand({128, dancers, c.window, 2}) * 2 - 1,
                        torch::randn({128, c.window + c.step, c.music_dim}),
                        torch::rand({128, dancers, c.window, 2}) * 2 - 1};
  auto optimizer = troupe::train::dbn_optimizer(model->parameters(), troupe::train::DbnTrainOptions{});
  const auto train_step = [&] {
    optimizer.zero_grad();
    auto loss = dbn_loss(model, batch);
    loss.total.backward();
    optimizer.step();
    return loss.total.item<float>();
  };
  state.counters["warm-up steps"] = troupe::bench::warm_up_until_the_heap_is_steady(train_step);
  for (auto _ : state) benchmark::DoNotOptimize(train_step());
}
BENCHMARK(BM_DbnTrainStep)->Arg(2)->Arg(5)->Unit(benchmark::kMillisecond)->Iterations(3);

// A 150-frame (5 s) clip for 5 dancers, seeded either by a formation (the whole clip is
// generated: 5 calls) or, as the official test loop does, by the first W = 100 frames (2 calls).
void BM_DbnGenerateClip(benchmark::State& state) {
  auto model = bench_model();
  const auto& c = model->config();
  const int64_t frames = 150, dancers = 5;
  const auto seed =
      state.range(0) == 0 ? torch::rand({1, dancers, 2}) * 2 - 1 : torch::rand({1, dancers, c.window, 2}) * 2 - 1;
  const auto music = torch::randn({1, frames, c.music_dim});
  for (auto _ : state) benchmark::DoNotOptimize(generate_trajectories(model, seed, music, frames));
}
BENCHMARK(BM_DbnGenerateClip)->ArgName("seed_frames_is_window")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// A 3-minute song (5400 frames) for 5 dancers from a formation.
void BM_DbnGenerateSong(benchmark::State& state) {
  auto model = bench_model();
  const auto& c = model->config();
  const int64_t frames = 5400;
  const auto seed = torch::rand({1, 5, 2}) * 2 - 1;
  const auto music = torch::randn({1, frames, c.music_dim});
  for (auto _ : state) benchmark::DoNotOptimize(generate_trajectories(model, seed, music, frames));
}
BENCHMARK(BM_DbnGenerateSong)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

// Google Benchmark's main plus --threads=N for libtorch's intra-op threads (default: all cores).
int main(int argc, char** argv) {
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--threads=", 10) == 0) {
      g_threads = std::atoi(argv[i] + 10);
    } else {
      args.push_back(argv[i]);
    }
  }
  int count = static_cast<int>(args.size());
  benchmark::Initialize(&count, args.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
