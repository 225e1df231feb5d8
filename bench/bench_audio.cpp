// Music front-end speed on a 3-minute synthetic song (44.1 kHz mono, whole file as one slice),
// single-threaded. The targets on one core: edge35 <= 0.4 s, bailando438 <= 2.3 s
// (librosa 0.9.2: 4.2 s and 23.3 s). Run pinned: taskset -c 0 build/bench/bench_audio
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "audio/chroma.h"
#include "audio/features.h"
#include "audio/hpss.h"
#include "audio/resample.h"
#include "audio/slice.h"

namespace {

using namespace troupe::audio;

// C-F-G-Am triads (1.25 s each), a 60-Hz kick at 123 BPM, noise hats on the off-beats and a
// 100 Hz -> 8 kHz chirp every 10 s: broadband, rhythmic, harmonic, like the golden "mix".
const Audio& song() {
  static const Audio audio = [] {
    constexpr int kRate = 44100;
    constexpr double kSeconds = 180.0;
    const std::vector<std::vector<double>> chords = {
        {261.63, 329.63, 392.00}, {349.23, 440.00, 523.25}, {392.00, 493.88, 587.33}, {440.00, 523.25, 659.25}};
    std::mt19937 rng(1);
    std::normal_distribution<double> noise(0.0, 1.0);
    Audio a;
    a.sample_rate = kRate;
    a.samples.resize(static_cast<size_t>(kSeconds * kRate));
    const double beat = 60.0 / 123.0;
    for (size_t i = 0; i < a.samples.size(); ++i) {
      const double t = static_cast<double>(i) / kRate;
      double v = 0.0;
      for (double f : chords[static_cast<size_t>(t / 1.25) % chords.size()]) v += 0.15 * std::sin(2 * M_PI * f * t);
      const double since_beat = std::fmod(t, beat);
      v += 0.4 * std::exp(-since_beat / 0.06) * std::sin(2 * M_PI * 60.0 * since_beat);
      const double since_hat = std::fmod(t + beat / 2, beat);
      v += 0.05 * std::exp(-since_hat / 0.01) * noise(rng);
      const double sweep = std::fmod(t, 10.0);
      v += 0.05 * std::sin(2 * M_PI * (100.0 * sweep + 0.5 * 790.0 * sweep * sweep));
      a.samples[i] = static_cast<float>(0.8 * v);
    }
    return whole_file_slice(a);
  }();
  return audio;
}

// Each benchmark fetches song() before its timed loop: the first call synthesises the song
// (~1.8 s), which would otherwise count in the first iteration.
void BM_Edge35WholeSong(benchmark::State& state) {
  const Audio& audio = song();
  for (auto _ : state) benchmark::DoNotOptimize(edge35_features(audio));
}
BENCHMARK(BM_Edge35WholeSong)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_Bailando438WholeSong(benchmark::State& state) {
  const Audio& audio = song();
  for (auto _ : state) benchmark::DoNotOptimize(bailando438_features(audio));
}
BENCHMARK(BM_Bailando438WholeSong)->Unit(benchmark::kMillisecond)->Iterations(3);

// The parts that dominate, for docs/audio.md's breakdown.
void BM_ResampleKaiserBest(benchmark::State& state) {
  const int rate = static_cast<int>(state.range(0));
  const Audio& audio = song();
  for (auto _ : state) benchmark::DoNotOptimize(resample(audio.samples, audio.sample_rate, rate, kKaiserBest));
}
BENCHMARK(BM_ResampleKaiserBest)->Arg(kEdgeRate)->Arg(kTempoFallbackRate)->Arg(kBailandoRate)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_ChromaCens15360(benchmark::State& state) {
  const std::vector<float> y = resample(song().samples, song().sample_rate, kEdgeRate, kKaiserBest);
  for (auto _ : state) benchmark::DoNotOptimize(chroma_cens(y, kEdgeRate));
}
BENCHMARK(BM_ChromaCens15360)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_Hpss30720(benchmark::State& state) {
  const std::vector<float> y = resample(song().samples, song().sample_rate, kBailandoRate, kKaiserBest);
  for (auto _ : state) benchmark::DoNotOptimize(hpss(y));
}
BENCHMARK(BM_Hpss30720)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_ChromaCqt30720(benchmark::State& state) {
  const std::vector<float> y = resample(song().samples, song().sample_rate, kBailandoRate, kKaiserBest);
  for (auto _ : state) benchmark::DoNotOptimize(chroma_cqt(y, kBailandoRate));
}
BENCHMARK(BM_ChromaCqt30720)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
