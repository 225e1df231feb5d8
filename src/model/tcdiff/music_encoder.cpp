#include "model/tcdiff/music_encoder.h"

#include "core/error.h"

namespace troupe::tcdiff {
namespace nn = torch::nn;

MusicEncoderImpl::MusicEncoderImpl(const TcdiffConfig& config) : heads_(config.heads) {
  const int64_t d = config.latent_dim;
  projection_ = register_module("projection", nn::Sequential(nn::Linear(config.music_dim, d), nn::ReLU(),
                                                             nn::Linear(d, d)));
  layers_ = register_module("layers", nn::ModuleList());
  for (int64_t i = 0; i < config.music_encoder_layers; ++i)
    layers_->push_back(EncoderLayer(d, config.heads, config.ff_dim, config.dropout));
  pool_projection_ = register_module(
      "pool_projection", nn::Sequential(LayerNormFp32(nn::LayerNormOptions({d})), nn::Linear(d, d), nn::SiLU(),
                                        nn::Linear(d, d)));
  null_tokens_ = register_parameter("null_tokens", torch::randn({1, 1, d}));
  null_pooled_ = register_parameter("null_pooled", torch::randn({1, d}));
}

EncodedMusic MusicEncoderImpl::forward(const torch::Tensor& music, const torch::Tensor& keep) {
  const int64_t S = music.size(1), d = null_pooled_.size(1);
  auto tokens = projection_->forward(music);
  const auto rotary = Rotary::at_positions(torch::arange(S, music.device()), d / heads_);
  for (const auto& layer : *layers_) tokens = layer->as<EncoderLayerImpl>()->forward(tokens, rotary);
  const auto keep_tokens = keep.view({-1, 1, 1});
  tokens = torch::where(keep_tokens, tokens, null_tokens_.expand_as(tokens));
  auto pooled = pool_projection_->forward(tokens.mean(1));
  pooled = torch::where(keep.view({-1, 1}), pooled, null_pooled_.expand_as(pooled));
  return {tokens, pooled, {}};
}

}  // namespace troupe::tcdiff
