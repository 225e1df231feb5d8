// Denoiser speed: one forward pass at the paper's size, a whole guided DDIM sample at the small
// size, and the machine's fp32 GEMM rate for scale. Counters: GFLOP/s from the hand FLOP count
// (model/tcdiff/flops.h) and the GEMM rate measured in the same run.
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include "diffusion/trajectory_diffusion.h"
#include "model/tcdiff/flops.h"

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

void BM_GemmFp32(benchmark::State& state) {
  const int64_t n = state.range(0);
  const auto a = torch::randn({n, 512}), b = torch::randn({512, 512});
  for (auto _ : state) benchmark::DoNotOptimize(torch::matmul(a, b));
  state.counters["GFLOP/s"] = benchmark::Counter(2.0 * n * 512 * 512, benchmark::Counter::kIsIterationInvariantRate,
                                                 benchmark::Counter::kIs1000);
}
BENCHMARK(BM_GemmFp32)->Arg(750)->Unit(benchmark::kMillisecond)->UseRealTime();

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

void BM_GuidedSample50(benchmark::State& state, const std::string& preset) {
  torch::manual_seed(0);
  const auto config = official_size(preset);
  motion::Normalizer normalizer = motion::Normalizer::fit(torch::randn({16, 151}));
  diffusion::TrajectoryDiffusion diffusion(tcdiff::Denoiser(config), normalizer);
  diffusion.denoiser()->eval();
  const auto music = torch::randn({1, 150, 876}), trajectory = torch::rand({1, 5, 150, 2}) * 2 - 1;
  for (auto _ : state) benchmark::DoNotOptimize(diffusion.sample(music, trajectory, {50, 1.0}, 2.0));
}
BENCHMARK_CAPTURE(BM_GuidedSample50, small, std::string("small"))->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);
BENCHMARK_CAPTURE(BM_GuidedSample50, paper, std::string("paper"))->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace

int main(int argc, char** argv) {
  torch::set_num_threads(2);  // the project's build machine has 2 cores
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
