#include "generate/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "audio/features.h"
#include "audio/slice.h"
#include "control/path_planner.h"
#include "core/error.h"
#include "data/prepare.h"
#include "diffusion/trajectory_diffusion.h"
#include "model/dancer_mask.h"
#include "model/dbn/generate.h"
#include "motion/blocks.h"
#include "motion/foot_lock.h"
#include "motion/representation.h"
#include "motion/skeleton.h"

namespace troupe::generate {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

data::CacheOptions feature_options(const Models& models) {
  data::CacheOptions options;
  options.window = models.motion.data.window;
  options.features = models.motion.data.features;
  return options;
}

// Window music (1, L, music_dim) for the L frames from motion frame `start`.
torch::Tensor music_features_at(const audio::Audio& song, int64_t start, const data::CacheOptions& options,
                                const std::string& source) {
  const auto first = static_cast<size_t>(static_cast<double>(start) / kFps * song.sample_rate);
  const auto count = static_cast<size_t>(static_cast<double>(options.window) / kFps * song.sample_rate);
  auto features = data::window_music_features(audio::slice_samples(song, first, count), options, source);
  return torch::from_blob(features.data(), {1, options.window, data::music_dim(options.features)}, torch::kFloat32)
      .clone();
}

// Window starts covering frames [0, frames): every `stride` frames, plus one ending with the song.
std::vector<int64_t> covering_starts(int64_t frames, int64_t window, int64_t stride) {
  std::vector<int64_t> starts;
  for (int64_t s = 0; s + window <= frames; s += stride) starts.push_back(s);
  if (starts.back() + window < frames) starts.push_back(frames - window);
  return starts;
}

// The DBN reads music for every frame of the song: the song tiled by windows, each frame's
// features from the one window holding it (the last window ends with the song). Frames
// [first, frames) only, from the windows that hold them. (1, frames - first, music_dim)
torch::Tensor song_music_track(const audio::Audio& song, int64_t frames, const data::CacheOptions& options,
                               const std::string& source, int64_t first = 0) {
  auto track = torch::empty({1, frames - first, data::music_dim(options.features)}, torch::kFloat32);
  for (const int64_t start : covering_starts(frames, options.window, options.window)) {
    const int64_t begin = std::max(start, first), end = start + options.window;
    if (end <= first) continue;
    track.narrow(1, begin - first, end - begin)
        .copy_(music_features_at(song, start, options, source).narrow(1, begin - start, end - begin));
  }
  return track;
}

void check_overlap(const Models& models, int64_t overlap) {
  const int64_t window = models.motion.data.window;
  if (overlap < 1 || overlap >= window) {
    throw Error("a window overlap of " + std::to_string(overlap) + " frames is outside 1 .. " +
                std::to_string(window - 1) + " (the model's windows are " + std::to_string(window) + " frames)");
  }
}

void check_dancers(const Models& models, int64_t dancers) {
  if (dancers < models.min_dancers() || dancers > models.max_dancers()) {
    std::ostringstream problem;
    problem << "model " << models.id << " serves " << models.min_dancers() << " to " << models.max_dancers()
            << " dancers, not " << dancers;
    const int64_t pad_to = models.motion.data.pad_to;
    if (pad_to > 0) problem << " (its motion model was trained padded to " << pad_to << ")";
    throw Error(problem.str());
  }
}

// (C, T, 2) metres from the planner.
torch::Tensor planned_trajectories(const control::FormationPlan& plan, int64_t dancers, int64_t frames) {
  control::Trajectories paths;
  try {
    paths = control::plan_paths(plan.keyframes, plan.swaps, static_cast<int>(frames), plan.options);
  } catch (const Error& e) {  // the planner names the keyframe or swap; the user needs the file too
    throw Error(plan.source + ": " + e.what());
  }
  if (paths.dancers != dancers) throw Error("the formation plan is for another number of dancers");
  auto xy = torch::empty({dancers, frames, 2}, torch::kFloat64);
  auto a = xy.accessor<double, 3>();
  for (int64_t d = 0; d < dancers; ++d) {
    for (int64_t t = 0; t < frames; ++t) {
      a[d][t][0] = paths.at(static_cast<int>(d), static_cast<int>(t)).x;
      a[d][t][1] = paths.at(static_cast<int>(d), static_cast<int>(t)).y;
    }
  }
  return xy;
}

// The DBN's paths (C, frames - first, 2) metres for frames [first, frames), rolled out from
// `seed` metres: (1, C, 2) a formation at frame `first`, or (1, C, H, 2) the paths of its first H
// frames (returned as they were smoothed with the rest).
torch::Tensor navigate(const audio::Audio& song, const std::string& source, Models& models,
                       const GenerateOptions& options, const torch::Tensor& seed, int64_t first, int64_t frames) {
  const motion::Normalizer& normalizer = models.dbn.data.normalizer;
  const auto xy_normalizer = normalizer.slice(motion::kTrajectoryBegin, motion::kTrajectoryEnd);
  const auto music =
      song_music_track(song, frames, feature_options(models), source, first).to(options.device);
  const auto normalized_seed = xy_normalizer.normalize_unclipped(seed).to(torch::kFloat32).to(options.device);
  const auto metres = dbn::generate_trajectories(models.dbn.model, normalized_seed, music, frames - first, &normalizer,
                                                 &options.floor_limits);
  return metres[0].to(torch::kCPU, torch::kFloat64);
}

// (C, T, 2) metres from the DBN, rolled out from a preset formation.
torch::Tensor navigator_trajectories(const audio::Audio& song, const std::string& source, Models& models,
                                     const GenerateOptions& options, int64_t frames) {
  const control::Formation formation =
      control::preset_formation(options.seed_formation, static_cast<int>(options.dancers), options.seed_spacing);
  auto seed = torch::empty({1, options.dancers, 2}, torch::kFloat64);
  for (int64_t d = 0; d < options.dancers; ++d) {
    seed[0][d][0] = formation[static_cast<size_t>(d)].x;
    seed[0][d][1] = formation[static_cast<size_t>(d)].y;
  }
  return navigate(song, source, models, options, seed, 0, frames);
}

// The first window begins with nothing known, or with the start pose.
diffusion::Inpainting first_window_known(const Models& models, const GenerateOptions& options, int64_t dancers) {
  if (!options.start_pose) return {};
  const auto known =
      start_pose_known(*options.start_pose, models.motion.data.normalizer, dancers, models.motion.data.window);
  return {known.values.to(options.device), known.mask.to(options.device)};
}

// Stage 2: normalized motion (C, T, 151) along `requested` (C, T, 2) metres. A fixed-count
// denoiser for more dancers samples padding dancers (on dancer 0's path, as a padded cache
// holds them), masked out, and they are dropped here.
torch::Tensor sample_motion(const audio::Audio& song, const std::string& source, Models& models,
                            const GenerateOptions& options, const torch::Tensor& requested) {
  const data::CacheOptions features = feature_options(models);
  const int64_t window = features.window, frames = requested.size(1);
  const MotionConditions conditions = motion_conditions(models, requested, options.device);
  const auto &trajectory = conditions.trajectory, &present = conditions.present;
  diffusion::TrajectoryDiffusion diffusion(models.motion.model, models.motion.data.normalizer, options.precision);
  auto motion =
      torch::zeros({1, conditions.dancers, frames, motion::kFrameDim}, torch::TensorOptions().device(options.device));
  const std::vector<int64_t> starts = covering_starts(frames, window, window - options.overlap_frames);
  int64_t generated_until = 0;
  for (size_t k = 0; k < starts.size(); ++k) {
    const int64_t start = starts[k];
    const diffusion::Inpainting known = k == 0 ? first_window_known(models, options, conditions.dancers)
                                               : diffusion::Inpainting{motion.narrow(2, start, generated_until - start), {}};
    auto sample = diffusion.sample(music_features_at(song, start, features, source).to(options.device),
                                   trajectory.narrow(2, start, window), options.ddim(),
                                   options.guidance_weight, known, present);
    if (known.mask.defined()) sample = torch::where(known.mask, known.values, sample);  // the last x0 is the model's
    write_window(motion, sample, start, generated_until - start);
    generated_until = start + window;
    if (options.progress) options.progress("motion", k + 1, starts.size());
  }
  return motion[0].narrow(0, 0, options.dancers).cpu();
}

}  // namespace

// The sample was inpainted from the overlap's frames, so the two agree closely and the fade
// hides what differs.
void write_window(torch::Tensor& motion, const torch::Tensor& sample, int64_t start, int64_t overlap) {
  const int64_t window = sample.size(2);
  if (overlap > 0) {
    const auto fade = torch::arange(1, overlap + 1, sample.options()).div(overlap + 1).view({1, 1, overlap, 1});
    const auto earlier = motion.narrow(2, start, overlap);
    earlier.copy_(earlier * (1 - fade) + sample.narrow(2, 0, overlap) * fade);
  }
  motion.narrow(2, start + overlap, window - overlap).copy_(sample.narrow(2, overlap, window - overlap));
}

MotionConditions motion_conditions(const Models& models, const torch::Tensor& requested, const torch::Device& device) {
  const int64_t real = requested.size(0), dancers = models.denoiser_dancers(real);
  auto present = model::first_present(1, real, dancers);
  if (present.defined()) present = present.to(device);
  const auto xy_normalizer = models.motion.data.normalizer.slice(motion::kTrajectoryBegin, motion::kTrajectoryEnd);
  const auto trajectory =
      data::pad_dancers(xy_normalizer.normalize_unclipped(requested).to(torch::kFloat32).unsqueeze(0), dancers, 1);
  return {trajectory.to(device), present, dancers};
}

torch::Tensor window_music(const audio::Audio& song, int64_t start, const Models& models, const std::string& source) {
  return music_features_at(song, start, feature_options(models), source);
}

control::BeatGrid song_beat_grid(const audio::Audio& song) {
  const audio::BeatTrack track = audio::edge_beats(audio::whole_file_slice(song));
  control::BeatGrid grid;
  for (const size_t frame : track.beats) grid.beat_times.push_back(static_cast<double>(frame) / audio::kEdgeFps);
  grid.duration = static_cast<double>(song.samples.size()) / song.sample_rate;
  return grid;
}

int64_t song_frames(const audio::Audio& song, int64_t window, const std::string& source) {
  const double seconds = static_cast<double>(song.samples.size()) / song.sample_rate;
  const auto frames = static_cast<int64_t>(std::floor(seconds * kFps));
  if (frames < window) {
    std::ostringstream problem;
    problem << "the song lasts " << seconds << " s, shorter than one " << static_cast<double>(window) / kFps
            << "-s window of the model";
    fail_file(source, problem.str());
  }
  return frames;
}

torch::Tensor floor_trajectories(const audio::Audio& song, const std::string& source, Models& models,
                                 const GenerateOptions& options) {
  check_dancers(models, options.dancers);
  models.to(options.device);
  const int64_t frames = song_frames(song, models.motion.data.window, source);
  return options.plan ? planned_trajectories(*options.plan, options.dancers, frames)
                      : navigator_trajectories(song, source, models, options, frames);
}

torch::Tensor continued_trajectories(const audio::Audio& song, const std::string& source, Models& models,
                                     const GenerateOptions& options, const torch::Tensor& history, int64_t frames) {
  const int64_t kept = history.size(1);
  const int64_t seed_frames = std::min<int64_t>(kept, models.dbn.model->config().window);
  const int64_t seed_start = kept - seed_frames;
  models.to(options.device);
  const auto paths =
      navigate(song, source, models, options, history.narrow(1, seed_start, seed_frames).unsqueeze(0), seed_start, frames);
  return paths.narrow(1, seed_frames, frames - kept);
}

Dance generate_dance(const audio::Audio& song, const std::string& source, Models& models,
                     const GenerateOptions& options) {
  check_overlap(models, options.overlap_frames);
  torch::manual_seed(options.seed);
  Dance dance;

  auto start = Clock::now();
  dance.trajectory_source = options.plan ? "plan" : "dbn";
  dance.requested = floor_trajectories(song, source, models, options);
  dance.seconds["trajectories"] = seconds_since(start);
  if (options.progress) options.progress("trajectories", 1, 1);

  start = Clock::now();
  const auto normalized = sample_motion(song, source, models, options, dance.requested);
  dance.seconds["motion"] = seconds_since(start);

  const motion::Normalizer& normalizer = models.motion.data.normalizer;
  const auto rows = normalized.reshape({-1, motion::kFrameDim});
  auto metric = motion::in_frame_blocks(rows.size(0), [&](int64_t begin, int64_t count) {
                  return normalizer.unnormalize(rows.narrow(0, begin, count).to(torch::kFloat64));
                }).view(normalized.sizes());
  if (options.start_pose) {  // the start pose comes back as given, even outside the training range
    const int64_t count = kStartPoseEnd - kStartPoseBegin;
    metric.narrow(1, 0, 1).narrow(-1, kStartPoseBegin, count).copy_(
        normalizer.unnormalize_unclipped(normalized.narrow(1, 0, 1).to(torch::kFloat64)).narrow(-1, kStartPoseBegin, count));
  }
  const motion::DecodedMotion decoded = motion::decode_motion(metric);
  dance.poses = decoded.motion.poses;
  dance.trans = decoded.motion.trans.clone();
  // The condition, exactly: un-normalizing clips to the training range, the plan need not. A
  // one-stage (Table 3 baseline) denoiser is not conditioned on the path and writes its own.
  if (!models.motion.model->config().one_stage_baseline) dance.trans.narrow(-1, 0, 2).copy_(dance.requested);
  dance.contacts = (decoded.contacts > 0.5).to(torch::kFloat32);
  if (options.foot_lock) {
    dance.poses = motion::lock_feet(dance.poses, dance.trans, dance.contacts).to(dance.poses.scalar_type());
    dance.feet_locked = true;
  }
  dance.joints = motion::forward_kinematics_axis_angle(motion::smpl_skeleton(), dance.poses, dance.trans);
  return dance;
}

}  // namespace troupe::generate
