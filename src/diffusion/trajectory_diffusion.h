#pragma once
// Trajectory-controllable diffusion (paper §3.3, Eq. 8): the floor trajectory (root x, y) is
// never noised; it is written into x_t before every denoiser call, so the model denoises the
// body around a path it is given. Classifier-free guidance over the music.
//
// `present` (B, C) bool, where given, marks padding dancers (false, model/dancer_mask.h): the
// denoiser ignores them and the losses leave them out; undefined means every dancer is real.
#include <torch/torch.h>

#include "diffusion/ddim.h"
#include "diffusion/losses.h"
#include "diffusion/schedule.h"
#include "model/tcdiff/denoiser.h"
#include "motion/normalizer.h"

namespace troupe::diffusion {

class TrajectoryDiffusion {
 public:
  TrajectoryDiffusion(tcdiff::Denoiser denoiser, motion::Normalizer normalizer);

  // x_t = sqrt(abar_t) x0 + sqrt(1 - abar_t) noise, with the clean trajectory of x0 written back
  // (unless the config asks for the one-stage baseline). x0, noise (B, C, S, 151); t (B,).
  torch::Tensor q_sample(const torch::Tensor& x0, const torch::Tensor& t, const torch::Tensor& noise) const;

  // One training example batch: random t, noise and music dropout -> the loss terms.
  // x0 (B, C, S, 151) normalized, music (B, S, F), present (B, C) or undefined.
  MotionLosses training_losses(const torch::Tensor& x0, const torch::Tensor& music, const torch::Tensor& present = {});

  // Music encoded for guidance: the B samples with music, then the same B without (2B rows),
  // in the denoiser's precision (diffusion/precision.h).
  tcdiff::EncodedMusic encode_for_guidance(const torch::Tensor& music);
  // unconditional + w (conditional - unconditional), both branches in one batched forward. The
  // denoiser sees x_t in its own precision; the result is in x_t's.
  torch::Tensor guided_x0(const torch::Tensor& x_t, const tcdiff::EncodedMusic& guidance_music, int64_t t,
                          double weight, const torch::Tensor& present = {});

  // A normalized sample (B, C, S, 151) whose channels 4-5 equal `trajectory` (B, C, S, 2,
  // normalized) exactly. With `known_prefix` (B, C, K, 151, normalized) the first K frames are
  // inpainted: held at the known frames noised to each step's level, so the rest continues
  // them; the returned first K frames are the model's final prediction there, for the caller to
  // cross-fade with the known ones (consecutive windows of a long dance). Uses the global torch
  // generator: seed it for reproducible results. With `present`, the padding dancers' part of
  // the sample is meaningless and the real dancers' part does not depend on it.
  torch::Tensor sample(const torch::Tensor& music, const torch::Tensor& trajectory, const DdimOptions& options,
                       double guidance_weight, const torch::Tensor& known_prefix = {},
                       const torch::Tensor& present = {});
  tcdiff::Denoiser& denoiser() { return denoiser_; }
  const motion::Normalizer& normalizer() const { return normalizer_; }
  const NoiseSchedule& schedule() const { return schedule_; }

 private:
  torch::Tensor with_trajectory(const torch::Tensor& x, const torch::Tensor& trajectory) const;
  torch::Tensor with_known_prefix(const torch::Tensor& x, const torch::Tensor& known, int64_t t) const;
  tcdiff::Denoiser denoiser_;
  motion::Normalizer normalizer_;
  NoiseSchedule schedule_;
  // fp32, or bf16 for a denoiser_in(.., kBf16) copy; read once, not from the parameter list per step.
  torch::ScalarType denoiser_dtype_;
};

}  // namespace troupe::diffusion
