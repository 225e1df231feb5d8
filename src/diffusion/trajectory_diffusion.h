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
#include "diffusion/precision.h"
#include "diffusion/schedule.h"
#include "model/tcdiff/denoiser.h"
#include "motion/normalizer.h"

namespace troupe::diffusion {

// What a sample keeps of known motion (inpainting): `values` (B, C, K, 151, normalized) held at
// every DDIM step, noised to that step's level, so the rest of the sample continues them. Without
// a mask they are the first K frames; with `mask` (bool, broadcastable to the sample, K = S) the
// entries where it is true (dancers, frames, channels: an edit keeps any of them).
struct Inpainting {
  torch::Tensor values, mask;
  bool empty() const { return !values.defined(); }
};

class TrajectoryDiffusion {
 public:
  // With kBf16, sampling runs every DDIM step but the last in a bf16 copy of the denoiser
  // (diffusion/precision.h) and the last, whose x0 is the sample, in `denoiser` itself: bf16's
  // rounding then stays out of the sample (docs/tcdiff_bf16.md, "The last step in fp32").
  TrajectoryDiffusion(tcdiff::Denoiser denoiser, motion::Normalizer normalizer, Precision precision = Precision::kFp32);

  // x_t = sqrt(abar_t) x0 + sqrt(1 - abar_t) noise, with the clean trajectory of x0 written back
  // (unless the config asks for the one-stage baseline). x0, noise (B, C, S, 151); t (B,).
  torch::Tensor q_sample(const torch::Tensor& x0, const torch::Tensor& t, const torch::Tensor& noise) const;

  // One training example batch: random t, noise and music dropout -> the loss terms.
  // x0 (B, C, S, 151) normalized, music (B, S, F), present (B, C) or undefined.
  MotionLosses training_losses(const torch::Tensor& x0, const torch::Tensor& music, const torch::Tensor& present = {});

  // Music encoded for guidance by `denoiser` (by default the fp32 one): the B samples with music,
  // then the same B without (2B rows), in that denoiser's dtype.
  tcdiff::EncodedMusic encode_for_guidance(const torch::Tensor& music) { return encode_for_guidance(denoiser_, music); }
  tcdiff::EncodedMusic encode_for_guidance(tcdiff::Denoiser& denoiser, const torch::Tensor& music);
  // unconditional + w (conditional - unconditional), both branches in one batched forward of the
  // denoiser that encoded `guidance_music`; x_t and the result fp32.
  torch::Tensor guided_x0(const torch::Tensor& x_t, const tcdiff::EncodedMusic& guidance_music, int64_t t,
                          double weight, const torch::Tensor& present = {}) {
    return guided_x0(denoiser_, x_t, guidance_music, t, weight, present);
  }
  torch::Tensor guided_x0(tcdiff::Denoiser& denoiser, const torch::Tensor& x_t,
                          const tcdiff::EncodedMusic& guidance_music, int64_t t, double weight,
                          const torch::Tensor& present = {});

  // A normalized sample (B, C, S, 151) whose channels 4-5 equal `trajectory` (B, C, S, 2,
  // normalized) exactly. With `known` (Inpainting) the known part is held at every step, so the
  // rest continues it; the returned known part is the model's final prediction there, for the
  // caller to cross-fade with the known values (consecutive windows of a long dance, an edit's
  // edges). Uses the global torch generator: seed it for reproducible results. With `present`,
  // the padding dancers' part of the sample is meaningless and the real dancers' part does not
  // depend on it.
  torch::Tensor sample(const torch::Tensor& music, const torch::Tensor& trajectory, const DdimOptions& options,
                       double guidance_weight, const Inpainting& known = {}, const torch::Tensor& present = {});
  tcdiff::Denoiser& denoiser() { return denoiser_; }
  const motion::Normalizer& normalizer() const { return normalizer_; }
  const NoiseSchedule& schedule() const { return schedule_; }

 private:
  torch::Tensor with_trajectory(const torch::Tensor& x, const torch::Tensor& trajectory) const;
  torch::Tensor with_known(const torch::Tensor& x, const Inpainting& known, int64_t t) const;
  tcdiff::Denoiser denoiser_;
  // The bf16 copy that samples all steps but the last; null for fp32 sampling.
  tcdiff::Denoiser fast_denoiser_{nullptr};
  motion::Normalizer normalizer_;
  NoiseSchedule schedule_;
};

}  // namespace troupe::diffusion
