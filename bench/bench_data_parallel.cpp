// Data-parallel cost (distributed.h): how long averaging one step's gradients over loopback Gloo
// takes for a denoiser of a given preset (default: paper, 63.5 M parameters), as the training
// loop does it (GradientSync's 25 MB buckets, filled by the backward pass's hooks), and the
// same gradients as one flat all-reduce.
//
//   build/bench/bench_data_parallel [--preset paper|small|tiny] [--nproc 2] [--repeats 5]
//
// Prints per-step milliseconds and the bandwidth of each, from rank 0.
#include <torch/torch.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "model/tcdiff/denoiser.h"
#include "train/distributed.h"
#include "train/launcher.h"

namespace {
using namespace troupe;

double seconds_of(const std::function<void()>& work, int repeats) {
  work();  // warm-up: connections, buffers
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < repeats; ++i) work();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / repeats;
}

int worker(const std::string& preset, int repeats) {
  const train::World world(train::WorldConfig::from_environment());
  tcdiff::Denoiser denoiser(tcdiff::tcdiff_preset(preset));
  const auto parameters = denoiser->parameters();
  int64_t elements = 0;
  for (const auto& p : parameters) elements += p.numel();
  train::GradientSync sync(world, parameters);
  // A backward pass that is nothing but its gradients, so the time is the averaging's.
  const auto backward = [&] {
    torch::Tensor total = torch::zeros({});
    for (const auto& p : parameters) total = total + p.sum();
    for (const auto& p : parameters) p.mutable_grad() = torch::Tensor();
    total.backward();
  };
  const double only_backward = seconds_of(backward, repeats);
  const double synced = seconds_of([&] { backward(); sync.finish(); }, repeats);
  auto flat = torch::ones({elements});
  const double one_flat = seconds_of([&] { world.average(flat); }, repeats);
  if (world.writes()) {
    const double megabytes = 4.0 * static_cast<double>(elements) / 1e6;
    std::printf("%s denoiser: %.1f M parameters, %.0f MB of gradients, %d processes, %lld buckets\n", preset.c_str(),
                static_cast<double>(elements) / 1e6, megabytes, world.size(), static_cast<long long>(sync.buckets()));
    std::printf("  gradients averaged in buckets during backward: %.1f ms per step (%.0f MB/s)\n",
                1e3 * (synced - only_backward), megabytes / (synced - only_backward));
    std::printf("  one flat all-reduce of the same bytes:         %.1f ms (%.0f MB/s)\n", 1e3 * one_flat,
                megabytes / one_flat);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string preset = "paper";
  int processes = 2, repeats = 5;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--preset") preset = argv[i + 1];
    if (flag == "--nproc") processes = std::atoi(argv[i + 1]);
    if (flag == "--repeats") repeats = std::atoi(argv[i + 1]);
  }
  torch::set_num_threads(1);
  if (std::getenv("WORLD_SIZE") != nullptr) return worker(preset, repeats);
  const auto result = train::run_local_workers(processes, std::vector<std::string>(argv + 1, argv + argc));
  if (!result.ok) std::fprintf(stderr, "bench_data_parallel: %s\n", result.problem.c_str());
  return result.ok ? 0 : 1;
}
