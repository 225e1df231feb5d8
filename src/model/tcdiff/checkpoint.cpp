#include "model/tcdiff/checkpoint.h"

#include "core/error.h"
#include "model/common/npz_archive.h"

namespace troupe::tcdiff {
namespace {

constexpr int64_t kMaxDiffusionSteps = 100000, kMaxWindow = 100000;

void require(bool ok, const std::string& problem) {
  if (!ok) throw Error("denoiser checkpoint: " + problem);
}

// The stored config must at least build a model; everything else is the writer's business.
void check_stored_config(const TcdiffConfig& c) {
  require(c.fusion == FusionMode::kPaper || c.fusion == FusionMode::kCountAgnostic, "unknown fusion mode");
  require(c.latent_dim >= 1 && c.heads >= 1 && c.latent_dim % c.heads == 0,
          "latent_dim must be a positive multiple of heads");
  require(c.frame_dim >= 1 && c.music_dim >= 1 && c.dancers >= 1 && c.max_dancers >= c.dancers,
          "frame_dim, music_dim and dancers must be >= 1, max_dancers >= dancers");
  require(c.layers >= 1 && c.ff_dim >= 1 && c.diffusion_steps >= 1 && c.window >= 1,
          "layers, ff_dim, diffusion_steps and window must be >= 1");
  // Every size counts into min_weight_count: a negative one would cancel others out of the bound
  // (found by fuzz_model_file: music_encoder_layers -4.8e18 let a 2.8 GB layer be built).
  require(c.music_encoder_layers >= 0 && c.fusion_hidden >= 1 && c.csl_layers >= 1 && c.csl_dim >= 1 &&
              c.context_dim >= 1,
          "music_encoder_layers must be >= 0; fusion_hidden, csl_layers, csl_dim and context_dim >= 1");
  // Sizes no weight bounds (min_weight_count bounds the rest against the file).
  require(c.diffusion_steps <= kMaxDiffusionSteps && c.window <= kMaxWindow,
          "diffusion_steps and window must be at most 100000");
}

}  // namespace

std::string fusion_mode_name(FusionMode mode) { return mode == FusionMode::kPaper ? "paper" : "count-agnostic"; }

FusionMode parse_fusion_mode(const std::string& name) {
  if (name == "paper") return FusionMode::kPaper;
  if (name == "count-agnostic") return FusionMode::kCountAgnostic;
  throw Error("unknown fusion mode '" + name + "' (choose paper or count-agnostic)");
}

template <class Archive>
void save_denoiser(Archive& archive, const Denoiser& model, const std::string& key) {
  model::write_config(archive, key + ".config.", model->config());
  model::write_weights(archive, key + ".weights", *model);
}

template <class Archive>
Denoiser load_denoiser(Archive& archive, const std::string& key) {
  try {
    const auto config = model::read_config<TcdiffConfig>(archive, key + ".config.");
    check_stored_config(config);
    model::check_weights_present(min_weight_count(config), model::stored_weight_count(archive, key + ".weights"),
                                 "denoiser checkpoint");
    Denoiser model(config);
    model::read_weights(archive, key + ".weights", *model, "denoiser checkpoint");
    return model;
  } catch (const c10::Error& e) {
    throw Error(std::string("denoiser checkpoint: ") + e.what_without_backtrace());
  }
}

template void save_denoiser(torch::serialize::OutputArchive&, const Denoiser&, const std::string&);
template void save_denoiser(model::NpzArchiveWriter&, const Denoiser&, const std::string&);
template Denoiser load_denoiser(torch::serialize::InputArchive&, const std::string&);
template Denoiser load_denoiser(model::NpzArchiveReader&, const std::string&);

void save_denoiser(const std::string& path, const Denoiser& model) {
  model::save_checkpoint(path, kDenoiserCheckpointFormat, [&](torch::serialize::OutputArchive& archive) { save_denoiser(archive, model); });
}

Denoiser load_denoiser(const std::string& path) {
  return model::load_checkpoint(path, kDenoiserCheckpointFormat, [](torch::serialize::InputArchive& archive) { return load_denoiser(archive); });
}

}  // namespace troupe::tcdiff
