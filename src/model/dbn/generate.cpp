#include "model/dbn/generate.h"

#include <algorithm>
#include <sstream>

#include "core/error.h"
#include "motion/representation.h"
#include "motion/savgol.h"

namespace troupe::dbn {
namespace {

// (B, C, 2) or (B, C, T0, 2) -> (B, C, T0, 2) as the model's dtype and device.
torch::Tensor seed_window(const torch::Tensor& seed, const torch::TensorOptions& options) {
  if (!((seed.dim() == 3 || seed.dim() == 4) && seed.size(-1) == 2 && seed.size(1) >= 1 &&
        (seed.dim() == 3 || seed.size(2) >= 1))) {
    std::ostringstream problem;
    problem << "DBN seed must be (batch, dancers, 2) or (batch, dancers, frames, 2), got " << seed.sizes();
    throw Error(problem.str());
  }
  return (seed.dim() == 3 ? seed.unsqueeze(2) : seed).to(options);
}

// Music padded at the end, by repeating its last frame, to `frames` frames. Only predictions of
// frames past the requested length read the padding, and those are discarded.
torch::Tensor padded_music(const torch::Tensor& music, int64_t frames) {
  const auto missing = frames - music.size(1);
  if (missing <= 0) return music;
  return torch::cat({music, music.narrow(1, music.size(1) - 1, 1).expand({music.size(0), missing, music.size(2)})}, 1);
}

// Puts the model in eval mode (no dropout) and restores its mode on leaving, so generation can
// run in the middle of training.
class EvalModeGuard {
 public:
  explicit EvalModeGuard(DanceBeatNavigator& model) : model_(model), was_training_(model->is_training()) {
    model_->eval();
  }
  ~EvalModeGuard() { model_->train(was_training_); }

 private:
  DanceBeatNavigator& model_;
  bool was_training_;
};

// The x, y part of a 2-feature or 151-d normalizer: the min-max scaling is per feature, so the
// root x, y features can be undone on their own.
motion::Normalizer floor_normalizer(const motion::Normalizer& normalizer) {
  if (normalizer.features() == 2) return normalizer;
  if (normalizer.features() == motion::kFrameDim) {
    return normalizer.slice(motion::kTrajectoryBegin, motion::kTrajectoryEnd);
  }
  throw Error("DBN generation: the normalizer has " + std::to_string(normalizer.features()) +
              " features; expected 2 (x, y) or " + std::to_string(motion::kFrameDim) + " (motion frames)");
}

// The part of `area` inside the normalizer's range (its [-1, 1] in metres).
FloorArea within_training_range(FloorArea area, const motion::Normalizer& xy) {
  const auto corners = xy.unnormalize_unclipped(torch::tensor({-1.0, -1.0, 1.0, 1.0}, torch::kFloat64).view({2, 2}));
  const auto low = std::get<0>(corners.min(0)), high = std::get<0>(corners.max(0));
  area.x_min = std::max(area.x_min, low[0].item<double>());
  area.x_max = std::min(area.x_max, high[0].item<double>());
  area.y_min = std::max(area.y_min, low[1].item<double>());
  area.y_max = std::min(area.y_max, high[1].item<double>());
  return area;
}

}  // namespace

torch::Tensor roll_out(DanceBeatNavigator& model, const torch::Tensor& seed, const torch::Tensor& music,
                       int64_t frames, const ChunkCorrection& correct) {
  const auto& c = model->config();
  const auto options = model->parameters().front().options();
  auto history = seed_window(seed, options);
  const auto batch = history.size(0), seed_frames = history.size(2);
  if (music.dim() != 3 || music.size(0) != batch || music.size(2) != c.music_dim || music.size(1) < frames ||
      frames < seed_frames) {
    std::ostringstream problem;
    problem << "DBN generation of " << frames << " frames from a " << seed_frames << "-frame seed " << seed.sizes()
            << " needs music (batch " << batch << ", >= " << frames << " frames, " << c.music_dim << "), got "
            << music.sizes() << (frames < seed_frames ? " (and frames >= the seed's frames)" : "");
    throw Error(problem.str());
  }
  if (seed_frames < c.step) {
    const auto last = history.narrow(2, seed_frames - 1, 1);
    history = torch::cat({history, last.expand({batch, history.size(1), c.step - seed_frames, 2})}, 2);
  }

  torch::NoGradGuard no_grad;
  EvalModeGuard eval(model);
  const auto song = padded_music(music.to(options), frames + c.step);
  auto trajectory = history;
  while (trajectory.size(2) < frames) {
    // The last min(known, W) frames predict frames known .. known+step-1 with their last `step` outputs.
    const auto known = trajectory.size(2);
    const auto context = std::min(known, c.window);
    const auto start = known - context;
    auto chunk = model->forward(trajectory.narrow(2, start, context), song.narrow(1, start, context + c.step), {},
                                c.step);
    if (correct) chunk = correct(trajectory.narrow(2, known - 1, 1), chunk);
    trajectory = torch::cat({trajectory, chunk}, 2);
  }
  return trajectory.narrow(2, 0, frames);
}

torch::Tensor smooth_trajectories(const torch::Tensor& trajectories, const DbnConfig& c) {
  const auto frames = trajectories.size(2);
  const auto window = std::min(c.savgol_window, frames % 2 == 1 ? frames : frames - 1);
  return motion::savgol_filter(trajectories, window, std::min(c.savgol_order, window - 1), 2);
}

torch::Tensor generate_trajectories(DanceBeatNavigator& model, const torch::Tensor& seed, const torch::Tensor& music,
                                    int64_t frames, const motion::Normalizer* normalizer, const FloorLimits* limits) {
  if (limits != nullptr && normalizer == nullptr) throw Error("DBN generation: floor limits need the normalizer");
  if (normalizer == nullptr) return smooth_trajectories(roll_out(model, seed, music, frames), model->config());
  const motion::Normalizer xy = floor_normalizer(*normalizer);
  if (limits == nullptr) return xy.unnormalize(smooth_trajectories(roll_out(model, seed, music, frames), model->config()));
  FloorLimits final_limits = *limits;
  final_limits.area = within_training_range(limits->area, xy);
  FloorLimits rollout_limits = final_limits;
  rollout_limits.min_distance += limits->rollout_margin;
  const ChunkCorrection within_limits = [&](const torch::Tensor& before, const torch::Tensor& chunk) {
    const auto metres =
        keep_within_limits(xy.unnormalize_unclipped(torch::cat({before, chunk}, 2)), before.size(2), rollout_limits);
    return xy.normalize_unclipped(metres.narrow(2, before.size(2), chunk.size(2)));
  };
  const auto smoothed = smooth_trajectories(roll_out(model, seed, music, frames, within_limits), model->config());
  return keep_within_limits(xy.unnormalize_unclipped(smoothed), 0, final_limits);
}

}  // namespace troupe::dbn
