#include "model/tcdiff/denoiser.h"

#include "core/error.h"
#include "model/dancer_mask.h"
#include "motion/representation.h"

namespace troupe::tcdiff {
namespace nn = torch::nn;
using torch::indexing::Slice;

DenoiserImpl::DenoiserImpl(const TcdiffConfig& config) : config_(config) {
  const int64_t d = config.latent_dim;
  input_projection_ = register_module("input_projection", nn::Linear(config.frame_dim, d));
  if (config.use_fusion_projection) fusion_projection_ = register_module("fusion_projection", FusionProjection(config));
  dancer_identity_ = register_module("dancer_identity", nn::Embedding(config.max_dancers, d));
  music_encoder_ = register_module("music_encoder", MusicEncoder(config));
  time_mlp_ = register_module("time_mlp", nn::Sequential(nn::Linear(d, 4 * d), nn::Functional(mish_in_fp32)));
  to_time_vector_ = register_module("to_time_vector", nn::Linear(4 * d, d));
  to_time_tokens_ = register_module("to_time_tokens", nn::Linear(4 * d, 2 * d));
  memory_norm_ = register_module("memory_norm", LayerNormFp32(nn::LayerNormOptions({d})));
  transformer_ = register_module("multi_dancer_transformer", MultiDancerTransformer(config));
}

torch::Tensor DenoiserImpl::forward(const torch::Tensor& x_t, const torch::Tensor& music, const torch::Tensor& t,
                                    const torch::Tensor& keep_music, const torch::Tensor& present) {
  return denoise(x_t, encode_music(music, keep_music), t, present);
}

EncodedMusic DenoiserImpl::encode_music(const torch::Tensor& music, const torch::Tensor& keep_music) {
  TORCH_CHECK(music.dim() == 3 && music.size(2) == config_.music_dim && keep_music.size(0) == music.size(0),
              "denoiser: expected music (B, S, ", config_.music_dim, ") and keep (B,), got ", music.sizes(), " and ",
              keep_music.sizes());
  return music_encoder_(music, keep_music);
}

torch::Tensor DenoiserImpl::denoise(const torch::Tensor& x_t, const EncodedMusic& music, const torch::Tensor& t,
                                    const torch::Tensor& present) {
  const int64_t B = x_t.size(0), C = x_t.size(1), S = x_t.size(2), d = config_.latent_dim;
  if (C < 1 || C > config_.max_dancers)
    throw Error("the motion model serves 1 to " + std::to_string(config_.max_dancers) + " dancers, got " +
                std::to_string(C));
  const int64_t rows = music.tokens.size(0);  // B, or G B for x_t shared by G condition groups
  TORCH_CHECK(x_t.size(3) == config_.frame_dim && rows % B == 0 && t.size(0) == rows && music.tokens.size(1) == S,
              "denoiser: expected x_t (B, C, S, ", config_.frame_dim, ") matching music tokens (G B, S, d) and t (G B), got ",
              x_t.sizes(), ", ", music.tokens.sizes(), " and ", t.sizes());
  model::check_present(present, B, C, "denoiser input");

  // Individual agents -> group agent -> + who is who. The body runs in its weights' dtype; x_t
  // may be fp32 over a bf16 body, and the trajectory is read from it unrounded.
  const auto body_dtype = input_projection_->weight.scalar_type();
  auto tokens = input_projection_(x_t.to(body_dtype));  // (B, C, S, d)
  if (fusion_projection_) tokens = fusion_projection_(tokens, present);
  tokens = tokens + dancer_identity_(torch::arange(C, x_t.device())).view({1, C, 1, d});

  // Conditions: the music and the diffusion time; memory = [music tokens ; 2 time tokens].
  const auto time_hidden = time_mlp_->forward(sinusoidal_time_embedding(t, d).to(body_dtype));
  const auto time_vector = to_time_vector_(time_hidden) + music.pooled;  // (B, d), drives FiLM
  const auto time_tokens = to_time_tokens_(time_hidden).view({rows, 2, d});
  const auto trajectory = x_t.index({"...", Slice(motion::kTrajectoryBegin, motion::kTrajectoryEnd)});
  if (!music.cross_keys_values.empty()) {  // the music rows are projected already; LayerNorm works per row
    return transformer_(tokens, memory_norm_(time_tokens), time_vector, music.tokens, trajectory, present,
                        &music.cross_keys_values);
  }
  const auto memory = memory_norm_(torch::cat({music.tokens, time_tokens}, 1));  // (B, S + 2, d)
  return transformer_(tokens, memory, time_vector, music.tokens, trajectory, present);
}

void DenoiserImpl::cache_music_keys_values(EncodedMusic& music) {
  music.cross_keys_values = transformer_->cross_keys_values(memory_norm_(music.tokens));
}

namespace {
int64_t count_parameters(const nn::Module& module) {
  int64_t n = 0;
  for (const auto& p : module.parameters()) n += p.numel();
  return n;
}
}  // namespace

std::map<std::string, int64_t> DenoiserImpl::parameter_counts() const {
  std::map<std::string, int64_t> counts;
  for (const auto& child : named_children()) counts[child.key()] = count_parameters(*child.value());
  // The Footwork Adaptor is part of the Multi-Dancer Transformer; report it on its own too.
  for (const auto& child : transformer_->named_children())
    if (child.key() == "footwork_adaptor") counts["footwork_adaptor (in the transformer)"] = count_parameters(*child.value());
  return counts;
}

}  // namespace troupe::tcdiff
