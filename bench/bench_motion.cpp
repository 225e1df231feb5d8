// Motion-core throughput: FK and the 151-d encoding at training-batch sizes.
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include "motion/representation.h"
#include "motion/skeleton.h"

namespace {
using namespace troupe::motion;

// A batch of `frames` random poses (dancers x window flattened), float32 as in training.
SmplMotion random_batch(int64_t frames) {
  torch::manual_seed(0);
  return {torch::randn({frames, 24, 3}) * 0.5, torch::randn({frames, 3})};
}

void BM_ForwardKinematics6d(benchmark::State& state) {
  torch::set_num_threads(1);
  const auto m = random_batch(state.range(0));
  const auto rot6d = encode_motion({m.poses.unsqueeze(0), m.trans.unsqueeze(0)})[0].narrow(-1, 7, 144).reshape({-1, 24, 6});
  for (auto _ : state) benchmark::DoNotOptimize(forward_kinematics_rot6d(smpl_skeleton(), rot6d, m.trans));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_ForwardKinematics6d)->Arg(600)->Arg(20 * 600)->Unit(benchmark::kMillisecond);

void BM_Encode151(benchmark::State& state) {
  torch::set_num_threads(1);
  const auto m = random_batch(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(encode_motion({m.poses.unsqueeze(0), m.trans.unsqueeze(0)}));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_Encode151)->Arg(600)->Arg(20 * 600)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
