// Evaluation throughput (issue 8): 100 five-second clips (150 frames at 30 fps) of 5 dancers
// scored against 100 reference clips under the clean protocol, plus the group metrics alone to
// show what dominates.
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <cmath>

#include "eval/evaluate.h"
#include "eval/features.h"
#include "common/box_body.h"
#include "eval/group.h"
#include "eval/mesh_tif.h"
#include "eval/tif.h"
#include "motion/skeleton.h"
#include "motion/up_axis.h"

namespace {
using namespace troupe;

constexpr int64_t kClips = 100, kDancers = 5, kFrames = 150;

// Smooth random dancing (each joint angle a random-phase sinusoid) for dancers 0.8 m apart, close
// enough for TIF's narrow phase to run; Z-up joints (C, T, 24, 3), a beat every 0.5 s.
eval::GroupClip random_clip(int seed) {
  torch::manual_seed(seed);
  const auto t = torch::arange(kFrames, torch::kFloat64).reshape({1, kFrames, 1, 1}) / 30.0;
  const auto poses = 0.4 * torch::sin(2 * M_PI * (0.2 + 1.8 * torch::rand({kDancers, 1, 24, 3}, torch::kFloat64)) * t +
                                      2 * M_PI * torch::rand({kDancers, 1, 24, 3}, torch::kFloat64));
  auto roots = torch::zeros({kDancers, kFrames, 3}, torch::kFloat64);
  roots.select(2, 0) = 0.8 * torch::arange(kDancers, torch::kFloat64).unsqueeze(1) + 0.1 * torch::sin(t.flatten());
  roots.select(2, 2).fill_(0.95);
  const auto stood_up = motion::yup_to_zup({poses, torch::zeros_like(roots)});
  eval::GroupClip clip;
  clip.joints = motion::forward_kinematics_axis_angle(motion::smpl_skeleton(), stood_up.poses, roots);
  clip.smpl = {stood_up.poses, roots};
  for (double beat = 0.25; beat < kFrames / 30.0; beat += 0.5) clip.music_beat_times.push_back(beat);
  return clip;
}

std::vector<eval::GroupClip> clip_set(int seed) {
  std::vector<eval::GroupClip> clips;
  for (int i = 0; i < kClips; ++i) clips.push_back(random_clip(seed + i));
  return clips;
}

void BM_EvaluateClean(benchmark::State& state) {
  torch::set_num_threads(static_cast<int>(state.range(0)));
  const auto generated = clip_set(0), reference = clip_set(1000);
  const auto protocol = eval::protocol_named("clean");
  for (auto _ : state) benchmark::DoNotOptimize(eval::evaluate(generated, reference, protocol));
  state.SetItemsProcessed(state.iterations() * kClips);
}
BENCHMARK(BM_EvaluateClean)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same 100 generated clips through one metric family each (1 thread).
template <typename Metric>
void run_per_clip(benchmark::State& state, Metric metric) {
  torch::set_num_threads(1);
  const auto clips = clip_set(0);
  for (auto _ : state)
    for (const auto& c : clips) benchmark::DoNotOptimize(metric(c.joints));
  state.SetItemsProcessed(state.iterations() * kClips);
}

void BM_TifCapsules(benchmark::State& state) {
  run_per_clip(state, [](const torch::Tensor& j) { return eval::trajectory_intersection_frequency(j); });
}
BENCHMARK(BM_TifCapsules)->Unit(benchmark::kMillisecond);

// The mesh TIF on a licence-free body of SMPL's size (bone boxes, 8832 vertices, 13524
// triangles), 10 of the clips: skinning every frame plus FCL's mesh tests where boxes overlap.
void BM_TifMesh(benchmark::State& state) {
  torch::set_num_threads(1);
  const auto body = testing::bone_box_body(0.06, 7);
  auto clips = clip_set(0);
  clips.resize(10);
  for (auto _ : state)
    for (const auto& c : clips) benchmark::DoNotOptimize(eval::mesh_colliding_pairs_per_frame(body, c.smpl));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(clips.size()));
}
BENCHMARK(BM_TifMesh)->Unit(benchmark::kMillisecond);

void BM_Gmc(benchmark::State& state) {
  run_per_clip(state, [](const torch::Tensor& j) {
    return eval::group_motion_correlation(motion::zup_to_yup_points(j), 1.0 / 30.0);
  });
}
BENCHMARK(BM_Gmc)->Unit(benchmark::kMillisecond);

void BM_KineticAndGeometricFeatures(benchmark::State& state) {
  run_per_clip(state, [](const torch::Tensor& j) {
    const auto yup = motion::zup_to_yup_points(j);
    return eval::kinetic_features(yup, {}).sum() + eval::geometric_features(yup).sum();
  });
}
BENCHMARK(BM_KineticAndGeometricFeatures)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
