#pragma once
// Music encoder of the denoiser: an MLP from the per-frame music features to the latent width,
// then pre-LN transformer encoder layers. For classifier-free guidance a sample's music can be
// replaced by learned "no music" embeddings.
#include <torch/torch.h>

#include <vector>

#include "model/tcdiff/config.h"
#include "model/tcdiff/layers.h"

namespace troupe::tcdiff {

struct EncodedMusic {
  torch::Tensor tokens;  // (B, S, d) per-frame music tokens (cross-attention memory)
  torch::Tensor pooled;  // (B, d) summary added to the FiLM time vector
  // Per decoder block, the cross-attention's keys and values of these tokens, which every step
  // of a sample reuses (Denoiser::cache_music_keys_values); empty until then.
  std::vector<KeysValues> cross_keys_values;
};

class MusicEncoderImpl : public torch::nn::Module {
 public:
  explicit MusicEncoderImpl(const TcdiffConfig& config);
  // music (B, S, F), keep (B,) bool: false = guidance's unconditional branch.
  EncodedMusic forward(const torch::Tensor& music, const torch::Tensor& keep);

 private:
  int64_t heads_;
  torch::nn::Sequential projection_{nullptr};
  torch::nn::ModuleList layers_{nullptr};
  torch::nn::Sequential pool_projection_{nullptr};
  torch::Tensor null_tokens_, null_pooled_;  // learned "no music" (1, 1, d) and (1, d)
};
TORCH_MODULE(MusicEncoder);

}  // namespace troupe::tcdiff
