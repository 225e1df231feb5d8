#pragma once
// The TCDiff denoiser (paper §3.3, Fig. 2): input linear layer, Fusion Projection, dancer
// identity, Multi-Dancer Transformer with the Footwork Adaptor; conditioned on the diffusion
// time and the music. It predicts the clean motion x0 of every dancer.
#include <torch/torch.h>

#include <map>
#include <string>

#include "model/tcdiff/config.h"
#include "model/tcdiff/fusion_projection.h"
#include "model/tcdiff/multi_dancer_transformer.h"
#include "model/tcdiff/music_encoder.h"

namespace troupe::tcdiff {

class DenoiserImpl : public torch::nn::Module {
 public:
  explicit DenoiserImpl(const TcdiffConfig& config);
  // x_t (B, C, S, 151) noisy motion with the clean trajectory in channels 4-5,
  // music (B, S, F), t (B,) integer diffusion times, keep_music (B,) bool, present (B, C) bool
  // (false: a padding dancer, model/dancer_mask.h) or undefined (all real)
  // -> x0 prediction (B, C, S, 151), in the weights' dtype. A real dancer's prediction does not
  // depend on what the padding dancers hold; theirs is meaningless. x_t may be fp32 for a bf16
  // denoiser: the trajectory is read from it before the cast.
  torch::Tensor forward(const torch::Tensor& x_t, const torch::Tensor& music, const torch::Tensor& t,
                        const torch::Tensor& keep_music, const torch::Tensor& present = {});
  // The same in two halves, so a sampler encodes the music once for all its steps:
  // music (B, S, F), keep (B,) -> tokens; then x_t, t and those tokens -> x0.
  // denoise() also takes x_t (B, C, S, 151) and present (B, C) shared by G groups of conditions,
  // music tokens and t of G B rows (both guidance branches: G = 2) -> (G B, C, S, 151), equal
  // to denoising x_t repeated G times; the input layers, the Fusion Projection and the first
  // block's self-attention then run once.
  EncodedMusic encode_music(const torch::Tensor& music, const torch::Tensor& keep_music);
  torch::Tensor denoise(const torch::Tensor& x_t, const EncodedMusic& music, const torch::Tensor& t,
                        const torch::Tensor& present = {});
  // Projects the music rows of every decoder block's cross-attention memory once, for all the
  // steps of a sample: the memory is [music tokens ; time tokens], and only the time tokens
  // change from step to step. denoise() then projects just the time tokens.
  void cache_music_keys_values(EncodedMusic& music);

  const TcdiffConfig& config() const { return config_; }
  // Parameter counts of the paper's parts (input/output, fusion, music, time, transformer, ...).
  std::map<std::string, int64_t> parameter_counts() const;

 private:
  TcdiffConfig config_;
  torch::nn::Linear input_projection_{nullptr};
  FusionProjection fusion_projection_{nullptr};
  torch::nn::Embedding dancer_identity_{nullptr};
  MusicEncoder music_encoder_{nullptr};
  torch::nn::Sequential time_mlp_{nullptr};
  torch::nn::Linear to_time_vector_{nullptr}, to_time_tokens_{nullptr};
  LayerNormFp32 memory_norm_{nullptr};
  MultiDancerTransformer transformer_{nullptr};
};
TORCH_MODULE(Denoiser);

}  // namespace troupe::tcdiff
