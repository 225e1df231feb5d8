#pragma once
// The Dance-Beat Navigator (TCDiff §3.2, Fig. 2 left): from every dancer's recent (x, y) and the
// music, predict where each dancer will be `step` frames later. Built from the paper's parts:
//
//   MusicEncoder        3-layer music-MLP                       (B, T+step, F)  -> (B, T+step, H)
//   TrajectoryEncoder   temporal LSTM per dancer, identity encoding + temporal PE,
//                       M trajectory-attention blocks (Eq. 3)   (B, C, T, 2)    -> (B, C, T, H)
//   MlpDecoder          4-layer LeakyReLU MLP                   (B, C, T, 2H)   -> (B, C, T, 2)
//
// Output frame t depends only on trajectory frames <= t and music frames <= t + step (the
// causal mask of Eq. 3, a forward LSTM and per-token MLPs), so one teacher-forced call trains all
// T predictions at once and autoregressive generation sees exactly what training saw.
#include <torch/torch.h>

#include "model/common/dropout.h"

#include "model/dbn/config.h"

namespace troupe::dbn {

// Sinusoidal encoding of positions 0..count-1 (Vaswani et al.): (count, dim), sin on even
// channels, cos on odd ones. The temporal PE uses it over frames within the window.
torch::Tensor sinusoidal_encoding(int64_t count, int64_t dim, const torch::TensorOptions& options);

// 3-layer music-MLP: Linear(F, Hm), LeakyReLU, Linear(Hm, Hm), LeakyReLU, Linear(Hm, H).
class MusicEncoderImpl : public torch::nn::Module {
 public:
  explicit MusicEncoderImpl(const DbnConfig& config);
  torch::Tensor forward(const torch::Tensor& music);  // (B, T, F) -> (B, T, H)

 private:
  torch::nn::Sequential mlp_{nullptr};
};
TORCH_MODULE(MusicEncoder);

// Keys and values in one product, rows (R, H) -> [k | v] (R, 2H): the two weights side by side,
// transposed, and the two biases.
struct KeyValueProjection {
  torch::Tensor weight_t, bias;
  torch::Tensor operator()(const torch::Tensor& rows) const { return torch::addmm(bias, rows, weight_t); }
};

// One trajectory-attention block, Eq. 3, as a pre-LN residual block:
//   h <- h + CausalAttention(queries from LN(h) + M, keys/values from LN(h), bias B, causal mask)
//   h <- h + MLP(LN(h))
// Tokens are (dancer, frame) pairs. Queries carry the music of their frame (the paper's M) on
// top of the token's own state, so dancers at the same frame can look at different things;
// keys and values are the position features (the paper's P). A token sees every dancer's
// frames up to its own frame. B is a learned per-head bias on the frame lag i - j. Padding
// dancers (model/dancer_mask.h) are never keys, so real dancers' outputs do not depend on them.
class TrajectoryAttentionImpl : public torch::nn::Module {
 public:
  explicit TrajectoryAttentionImpl(const DbnConfig& config);
  // tokens (B, N = C*T, H) dancer-major (token d*T + t), music (B, N, H) the music feature of
  // each token's frame, T frames per dancer, present (B, C) bool (false: a padding dancer, never
  // a key) or undefined. Returns the outputs of every dancer's last `outputs` frames (all T when
  // 0): (B, C*outputs, H), token d*outputs + t.
  torch::Tensor forward(const torch::Tensor& tokens, const torch::Tensor& music, int64_t frames,
                        const torch::Tensor& present = {}, int64_t outputs = 0);

 private:
  torch::Tensor causal_attention(const torch::Tensor& queries_in, const torch::Tensor& keys_in, int64_t frames,
                                 const torch::Tensor& present);
  torch::Tensor split_heads(const torch::Tensor& x) const;  // (B, N, H) -> (B, heads, N, d)
  KeyValueProjection key_value_projection() const;
  // forward() in inference when every frame is an output (dropout off): the per-token work in
  // two chunked calls around the attention kernel instead of five.
  torch::Tensor forward_every_frame(const torch::Tensor& tokens, const torch::Tensor& music, int64_t frames,
                                    const torch::Tensor& present);

  int64_t heads_;
  torch::nn::LayerNorm norm_attention_{nullptr}, norm_mlp_{nullptr};
  torch::nn::Linear query_{nullptr}, key_{nullptr}, value_{nullptr}, out_{nullptr};
  torch::Tensor lag_bias_;  // B of Eq. 3: (heads, W), entry [h, k] is added at lag k
  torch::nn::Sequential mlp_{nullptr};
  model::Dropout dropout_{nullptr};
};
TORCH_MODULE(TrajectoryAttention);

class TrajectoryEncoderImpl : public torch::nn::Module {
 public:
  explicit TrajectoryEncoderImpl(const DbnConfig& config);
  // trajectories (B, C, T, 2), music (B, T, H) encoded music of the input frames, present
  // (B, C) bool or undefined -> the features of the last `outputs` frames (B, C, outputs, H).
  torch::Tensor forward(const torch::Tensor& trajectories, const torch::Tensor& music, const torch::Tensor& present,
                        int64_t outputs);

 private:
  torch::nn::LSTM lstm_{nullptr};           // over time, one sequence per (sample, dancer)
  torch::nn::Embedding identity_{nullptr};  // IE: which dancer, (max_dancers, H)
  torch::nn::ModuleList blocks_{nullptr};
  torch::nn::LayerNorm norm_out_{nullptr};
};
TORCH_MODULE(TrajectoryEncoder);

// 4-layer LeakyReLU MLP from [trajectory feature of frame t ‖ music of frame t + step] to the
// normalized (x, y) at t + step: 2H -> 2H -> 2H -> H -> 2.
class MlpDecoderImpl : public torch::nn::Module {
 public:
  explicit MlpDecoderImpl(const DbnConfig& config);
  torch::Tensor forward(const torch::Tensor& features);  // (..., 2H) -> (..., 2)

 private:
  torch::nn::Sequential mlp_{nullptr};
};
TORCH_MODULE(MlpDecoder);

class DanceBeatNavigatorImpl : public torch::nn::Module {
 public:
  explicit DanceBeatNavigatorImpl(const DbnConfig& config);
  // trajectories (B, C, T, 2) normalized, 1 <= C <= max_dancers, 1 <= T <= window;
  // music (B, T + step, music_dim) at motion rate, aligned with the trajectory's first frame.
  // present: (B, C) bool, false for padding dancers (model/dancer_mask.h); undefined: all real.
  // Every dancer is predicted, but a real dancer's prediction is the same whatever the padding
  // holds, and the same as without the padding dancers (the LSTM and decoder run per dancer).
  // Returns (B, C, T, 2): output frame t is the predicted position at input frame t + step.
  // With outputs = n > 0, only the last n of those, (B, C, n, 2), for less work: generation
  // reads the newest `step` predictions only. Shape errors throw troupe::Error.
  torch::Tensor forward(const torch::Tensor& trajectories, const torch::Tensor& music,
                        const torch::Tensor& present = {}, int64_t outputs = 0);

  const DbnConfig& config() const { return config_; }

 private:
  void check_inputs(const torch::Tensor& trajectories, const torch::Tensor& music, const torch::Tensor& present,
                    int64_t outputs) const;

  DbnConfig config_;
  MusicEncoder music_encoder_{nullptr};
  TrajectoryEncoder trajectory_encoder_{nullptr};
  MlpDecoder decoder_{nullptr};
};
TORCH_MODULE(DanceBeatNavigator);

}  // namespace troupe::dbn
