#pragma once
// Whole-song trajectory generation (TCDiff §3.2): from a seed formation, the DBN predicts
// `step` frames at a time from the last W frames of its own output and the music, for any
// number of frames; the result is then Savitzky-Golay smoothed and, if a normalizer is given,
// un-normalized to metres. A deterministic function of (weights, seed, music): no sampling.
#include <torch/torch.h>

#include <functional>
#include <string>

#include "model/dbn/floor_limits.h"

#include "model/dbn/navigator.h"
#include "motion/normalizer.h"

namespace troupe::dbn {

// Corrects each predicted chunk (B, C, step, 2) given the frame before it (B, C, 1, 2), both
// normalized, before it is fed back; empty: chunks are fed back as predicted.
using ChunkCorrection = std::function<torch::Tensor(const torch::Tensor& before, const torch::Tensor& chunk)>;

// Autoregressive roll-out in normalized space, unsmoothed.
//   seed: (B, C, 2) a formation at frame 0 (e.g. a control/formation.h preset, normalized), or (B, C, T0, 2) the first T0 frames.
//         A seed shorter than `step` is held still up to frame step-1 (the model's first
//         prediction is for frame `step`).
//   music: (B, L, music_dim) at motion rate from frame 0, L >= frames.
// Returns (B, C, frames, 2), frames >= T0; the seed frames are returned unchanged. A shorter
// roll-out is a prefix of a longer one. Shape errors throw troupe::Error.
torch::Tensor roll_out(DanceBeatNavigator& model, const torch::Tensor& seed, const torch::Tensor& music,
                       int64_t frames, const ChunkCorrection& correct = {});

// Savitzky-Golay along time of (B, C, L, 2) with the config's window and order, shrunk to the
// longest odd window that fits when L is shorter (a polynomial of degree <= order is kept exactly).
torch::Tensor smooth_trajectories(const torch::Tensor& trajectories, const DbnConfig& config);

// roll_out, then smoothing, then (if `normalizer` is non-null) un-normalization. The normalizer
// is either the 2-feature (x, y) one or the 151-d motion one (its root x, y features are used).
// With `limits` (which need the normalizer, for metres), every chunk is held to them before it
// is fed back, and the smoothed result once more, their area narrowed to the normalizer's
// range (the roots stay where un-normalizing is exact).
torch::Tensor generate_trajectories(DanceBeatNavigator& model, const torch::Tensor& seed, const torch::Tensor& music,
                                    int64_t frames, const motion::Normalizer* normalizer = nullptr,
                                    const FloorLimits* limits = nullptr);

}  // namespace troupe::dbn
