#pragma once
// A whole-song group dance (paper §3, Fig. 2), the two stages in turn:
//
//  1. Floor trajectories (C, T, 2) for every frame of the song: from a formation plan through
//     the path planner (control/), or from the Dance-Beat Navigator rolled out over the song
//     from a seed formation.
//  2. Body motion along them by the trajectory-controllable diffusion model, window by window:
//     windows of L frames overlapping by `overlap_frames` (the last one ending with the song),
//     each window's overlap inpainted from the previous window's last frames and then
//     cross-faded with them, so windows join without a seam; the trajectory is the clean
//     condition, so the roots follow it exactly.
//  3. Optionally, foot locking (motion/foot_lock.h): the feet held still wherever the model
//     predicts a contact, by inverse kinematics on the legs; the roots are untouched.
//
// Every window's music is computed from its own PCM16 slice exactly as training saw it
// (data/prepare.h window_music_features). Output frames: T = floor(30 · song seconds).
#include <torch/torch.h>

#include <functional>
#include <map>
#include <optional>
#include <string>

#include "audio/decode.h"
#include "control/plan.h"
#include "diffusion/ddim.h"
#include "diffusion/precision.h"
#include "generate/models.h"
#include "generate/start_pose.h"
#include "model/dbn/floor_limits.h"

namespace troupe::generate {

constexpr double kFps = 30.0;

struct GenerateOptions {
  int64_t dancers = 4;
  uint64_t seed = 0;
  // DDIM steps per window. With the bundled model 20 steps dance as well as 50 (foot skate,
  // beat alignment and PFC within 4 %, docs/generate.md) in 40 % of the time.
  int64_t sampling_steps = 20;
  double guidance_weight = 2.0;
  // DDIM's stochasticity: 1, the official sampler's, adds DDPM's posterior noise at each step.
  double eta = 1.0;
  diffusion::DdimOptions ddim() const { return {sampling_steps, eta}; }
  // The denoiser's number format while sampling (diffusion/precision.h): bf16 is faster on CPUs
  // with AVX-512 BF16, its samples close to fp32's (docs/tcdiff_bf16.md).
  diffusion::Precision precision = diffusion::Precision::kFp32;
  // Frames each window shares with the previous one. Inpainting makes a window continue what
  // came before, so 20 frames of a 4-s window join as smoothly as EDGE's half overlap (60
  // here) with a third fewer windows (docs/generate.md). 1 .. L-1.
  int64_t overlap_frames = 20;
  // Plant the feet where the model predicts contact (motion/foot_lock.h), after sampling.
  bool foot_lock = true;
  std::optional<control::FormationPlan> plan;  // stage 1 by the planner instead of the DBN
  std::optional<StartPose> start_pose;         // every dancer's first frame (generate/start_pose.h)
  std::string seed_formation = "line";         // the DBN's first frame (control/formation.h preset)
  double seed_spacing = 1.2;
  dbn::FloorLimits floor_limits;  // the DBN's trajectories keep to them (a plan has its own)
  torch::Device device = torch::kCPU;  // where both networks run (model/common/device.h)
  // (stage, done, total): "trajectories" once, "motion" per window.
  std::function<void(const std::string&, size_t, size_t)> progress;
};

struct Dance {
  torch::Tensor poses;      // (C, T, 24, 3) axis-angle, Z-up
  torch::Tensor trans;      // (C, T, 3) metres
  torch::Tensor joints;     // (C, T, 24, 3) FK positions
  torch::Tensor contacts;   // (C, T, 4) 0/1, as the model predicts them
  torch::Tensor requested;  // (C, T, 2) the trajectory the motion was conditioned on
  std::string trajectory_source;             // "plan" or "dbn"
  bool feet_locked = false;                  // foot locking was applied to poses and joints
  std::map<std::string, double> seconds;     // wall time per stage
  int64_t frames() const { return poses.size(1); }
};

// What the denoiser is conditioned on for the dancers of `requested` (C, T, 2) metres: their
// normalized paths (1, C', T, 2) and the present mask (1, C', false for padding) or undefined,
// where C' is the denoiser's dancer count (Models::denoiser_dancers: a fixed-count denoiser
// pads with copies of dancer 0, as a padded cache holds them). On `device`.
struct MotionConditions {
  torch::Tensor trajectory, present;
  int64_t dancers = 0;  // C'
};
MotionConditions motion_conditions(const Models& models, const torch::Tensor& requested, const torch::Device& device);

// Writes a window's sample (1, C, L, 151) into motion (1, C, T, 151) at `start`, its first
// `overlap` frames cross-faded from what is there (weight 1 -> 0) into the sample's (0 -> 1).
void write_window(torch::Tensor& motion, const torch::Tensor& sample, int64_t start, int64_t overlap);

// The music features (1, L, music_dim) of the model's window of L frames from motion frame
// `start`, as the denoiser reads them.
torch::Tensor window_music(const audio::Audio& song, int64_t start, const Models& models, const std::string& source);

// The song's beats by the front-end's tracker: for plans and edits on bars and beats, and the
// report.
control::BeatGrid song_beat_grid(const audio::Audio& song);

// The song's motion frame count, and the error for songs shorter than one window.
int64_t song_frames(const audio::Audio& song, int64_t window, const std::string& source);

// Stage 1 alone: (C, T, 2) metres, T = song_frames. Throws Error as generate_dance does.
torch::Tensor floor_trajectories(const audio::Audio& song, const std::string& source, Models& models,
                                 const GenerateOptions& options);

// Stage 1 continued after the paths `history` (C, H, 2) metres of frames [0, H): the DBN's
// paths (C, frames - H, 2) for frames [H, frames), rolled out from the last DBN window of the
// history (the song is the one the history was danced to, at least `frames` long).
torch::Tensor continued_trajectories(const audio::Audio& song, const std::string& source, Models& models,
                                     const GenerateOptions& options, const torch::Tensor& history, int64_t frames);

// Runs both stages. Throws Error for a dancer count the models cannot serve, a plan for another
// count, an overlap outside 1 .. L-1, or a song shorter than one window. Deterministic for a given seed on one machine.
Dance generate_dance(const audio::Audio& song, const std::string& source, Models& models,
                     const GenerateOptions& options);

}  // namespace troupe::generate
