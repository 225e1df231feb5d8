#pragma once
// The DBN objective (TCDiff §3.2, "Loss of DBN"):
//   L_dbn = L_recon + lambda_v L_v + lambda_DistCon L_DistCon
// on normalized (B, C, T, 2) predictions and targets, and the training windows they come from.
// Every term takes an optional (B, C) bool mask of the real dancers (model/dancer_mask.h):
// padding dancers then count nowhere; undefined or all true gives the unmasked value exactly.
#include <torch/torch.h>

#include <string>
#include <utility>
#include <vector>

#include "model/dbn/config.h"
#include "model/dbn/navigator.h"

namespace troupe::dbn {

// Mean squared error over every coordinate (of the real dancers).
torch::Tensor reconstruction_loss(const torch::Tensor& prediction, const torch::Tensor& target,
                                  const torch::Tensor& present = {});

// Mean squared error of the per-dancer frame-to-frame displacement (the velocity loss of EDGE).
torch::Tensor velocity_loss(const torch::Tensor& prediction, const torch::Tensor& target,
                            const torch::Tensor& present = {});

// Eq. 4. kAll: (1/(C-1)) sum over the C(C,2) pairs i<j of
//   ||(p^{w,i} - p^{w,j}) - (p̂^{w,i} - p̂^{w,j})||^2,
// averaged over frames w and the batch (Eq. 4 sums over w; the mean keeps the term's size
// independent of the window length). Zero for one dancer. Invariant to a translation shared by
// all dancers of a frame: only the spacing is compared.
// kAdjacent: the official code's MSE of the differences between dancers d and d+1.
// With a mask, only pairs of two real dancers count: kAll uses each sample's own real count P
// in 1/(P-1) (a sample with one real dancer contributes 0 to the batch mean); kAdjacent
// averages over the adjacent pairs that are both real.
torch::Tensor distance_consistency_loss(const torch::Tensor& prediction, const torch::Tensor& target,
                                        DistConPairs pairs = DistConPairs::kAll, const torch::Tensor& present = {});

// The weighted total and its named terms, for backward() and for progress display.
struct DbnLoss {
  torch::Tensor total, recon, velocity, distcon;              // scalars; total carries the graph
  std::vector<std::pair<std::string, double>> terms() const;  // {"loss", "recon", "vel", "distcon"}
};

DbnLoss dbn_loss(const torch::Tensor& prediction, const torch::Tensor& target, const DbnConfig& config,
                 const torch::Tensor& present = {});

// One teacher-forced training example: input frames [s, s+W), music [s, s+W+step),
// targets [s+step, s+W+step).
struct DbnWindow {
  torch::Tensor trajectories;  // (B, C, W, 2)
  torch::Tensor music;         // (B, W + step, music_dim)
  torch::Tensor targets;       // (B, C, W, 2)
  torch::Tensor present;       // (B, C) bool, false for padding dancers; undefined: all real
};

// Cuts the window starting at frame `start` out of whole clips: trajectories (B, C, T, 2),
// music (B, T, music_dim), present (B, C) or undefined. Needs start + W + step <= T; throws
// troupe::Error otherwise.
DbnWindow window_at(const torch::Tensor& trajectories, const torch::Tensor& music, int64_t start,
                    const DbnConfig& config, const torch::Tensor& present = {});

// Forward + loss, the body of a training step: the caller zeroes gradients, calls
// loss.total.backward() and steps its optimizer.
DbnLoss dbn_loss(DanceBeatNavigator& model, const DbnWindow& window);

}  // namespace troupe::dbn
