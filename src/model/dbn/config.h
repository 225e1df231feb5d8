#pragma once
// Every hyper-parameter of the Dance-Beat Navigator (TCDiff §3.2), with the paper's values where
// it gives them and the official code's where it is silent (tcdiff_reference.md §2).
#include <cstdint>
#include <string>

namespace troupe::dbn {

// Which dancer pairs the Distance-Consistency loss compares.
enum class DistConPairs : int64_t {
  kAll = 0,       // all C(C,2) pairs with the 1/(C-1) factor of Eq. 4 (the paper)
  kAdjacent = 1,  // dancers d and d+1 only, plain mean (the official code, for comparisons)
};

struct DbnConfig {
  // Data. One call reads W frames of every dancer's (x, y), normalized, plus the music of
  // W + step frames, and predicts each input frame's position `step` frames later: inputs
  // [s, s+W) -> targets [s+step, s+W+step). step = 1 is the paper's frame-by-frame recursion;
  // the official code uses W = 100, step = 25 (25 new frames per call).
  int64_t window = 100;  // W
  int64_t step = 25;
  int64_t music_dim = 35;    // per motion frame: 35 for the paper's features, 876 for the official 438-d packed 2:1
  int64_t max_dancers = 10;  // rows of the identity encoding; any C in 1..max_dancers runs

  // Trajectory Encoder.
  int64_t hidden = 64;         // width of the LSTM, music-MLP output, attention and decoder
  int64_t lstm_layers = 3;     // the temporal LSTM run over each dancer's coordinates
  int64_t music_hidden = 256;  // inner width of the 3-layer music-MLP
  int64_t blocks = 6;          // M, trajectory-attention blocks
  int64_t heads = 8;
  int64_t mlp_ratio = 4;  // the block MLP's inner width is mlp_ratio * hidden
  double dropout = 0.1;   // on the residual branches

  // Loss: L_dbn = L_recon + lambda_v L_v + lambda_DistCon L_DistCon.
  double lambda_velocity = 2.0;
  double lambda_distcon = 2.0;
  DistConPairs distcon_pairs = DistConPairs::kAll;

  // Savitzky-Golay smoothing of generated trajectories (the official helper's values).
  int64_t savgol_window = 21;
  int64_t savgol_order = 3;

  // AdamW as the official trainer sets it (tcdiff_reference.md §2.4).
  double learning_rate = 2e-3;
  double adam_beta1 = 0.5;
  double adam_beta2 = 0.9;
  double weight_decay = 1e-6;

  int64_t head_dim() const { return hidden / heads; }
  // Throws troupe::Error naming the first inconsistent field.
  void validate() const;

  // "paper": the defaults above (8 heads, hidden 64, M = 6, a 3-layer LSTM);
  // "small": a CPU-trainable model (W 60, step 15, hidden 32, 3 blocks of 4 heads);
  // "tiny": for tests (W 16, step 4, hidden 16, 2 blocks, no dropout).
  static DbnConfig paper();
  static DbnConfig small();
  static DbnConfig tiny();
  static DbnConfig preset(const std::string& name);  // throws troupe::Error for unknown names
};

}  // namespace troupe::dbn
