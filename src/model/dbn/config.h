#pragma once
// Every hyper-parameter of the Dance-Beat Navigator (TCDiff §3.2), with the paper's values where
// it gives them and the official code's where it is silent (tcdiff_reference.md §2).
#include <cstdint>
#include <string>

#include "model/common/config_fields.h"

namespace troupe::dbn {

// Which dancer pairs the Distance-Consistency loss compares.
enum class DistConPairs : int64_t {
  kAll = 0,       // all C(C,2) pairs with the 1/(C-1) factor of Eq. 4 (the paper)
  kAdjacent = 1,  // dancers d and d+1 only, plain mean (the official code, for comparisons)
};

// Every DbnConfig field, once: X(type, name, default) (model/common/config_fields.h).
//
// Data. One call reads W frames of every dancer's (x, y), normalized, plus the music of W + step
// frames, and predicts each input frame's position `step` frames later: inputs [s, s+W) ->
// targets [s+step, s+W+step). step = 1 is the paper's frame-by-frame recursion; the official code
// uses W = 100, step = 25 (25 new frames per call). music_dim is 35 for the paper's features, 876
// for the official 438-d packed 2:1; any C in 1..max_dancers runs.
//
// Trajectory Encoder: a temporal LSTM over each dancer's coordinates, a 3-layer music-MLP and M
// trajectory-attention blocks, all `hidden` wide; the block MLP's inner width is mlp_ratio *
// hidden; dropout on the residual branches.
//
// Loss: L_dbn = L_recon + lambda_v L_v + lambda_DistCon L_DistCon. Generated trajectories are
// smoothed by Savitzky-Golay with the official helper's window and order.
#define TROUPE_DBN_CONFIG_FIELDS(X)                     \
  X(int64_t, window, 100) /* W */                       \
  X(int64_t, step, 25)                                  \
  X(int64_t, music_dim, 35)                             \
  X(int64_t, max_dancers, 10) /* identity-table rows */ \
  X(int64_t, hidden, 64)                                \
  X(int64_t, lstm_layers, 3)                            \
  X(int64_t, music_hidden, 256) /* music-MLP width */   \
  X(int64_t, blocks, 6)         /* M */                 \
  X(int64_t, heads, 8)                                  \
  X(int64_t, mlp_ratio, 4)                              \
  X(double, dropout, 0.1)                               \
  X(double, lambda_velocity, 2.0)                       \
  X(double, lambda_distcon, 2.0)                        \
  X(DistConPairs, distcon_pairs, DistConPairs::kAll)    \
  X(int64_t, savgol_window, 21)                         \
  X(int64_t, savgol_order, 3)

struct DbnConfig {
  TROUPE_DBN_CONFIG_FIELDS(TROUPE_CONFIG_MEMBER)

  int64_t head_dim() const { return hidden / heads; }
  // Throws troupe::Error naming the first inconsistent field.
  void validate() const;
  // A lower bound on the network's weight count (its weight matrices, the lag biases and the
  // identity table; biases and norms left out), computed without building it. In double: a
  // crafted config's count may pass int64.
  double min_weight_count() const;

  // "paper": the defaults above (8 heads, hidden 64, M = 6, a 3-layer LSTM);
  // "small": a CPU-trainable model (W 60, step 15, hidden 32, 3 blocks of 4 heads);
  // "tiny": for tests (W 16, step 4, hidden 16, 2 blocks, no dropout).
  static DbnConfig paper();
  static DbnConfig small();
  static DbnConfig tiny();
  static DbnConfig preset(const std::string& name);  // throws troupe::Error for unknown names
};

TROUPE_CONFIG_VISITOR(DbnConfig, TROUPE_DBN_CONFIG_FIELDS)

}  // namespace troupe::dbn
