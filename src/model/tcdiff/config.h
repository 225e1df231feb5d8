#pragma once
// Every hyper-parameter of the trajectory-controllable denoiser and its diffusion, with the
// paper's defaults (TCDiff §3.3 and Implementation Details; the official code's values where
// the paper is silent, tcdiff_reference.md §3).
#include <cstdint>
#include <string>

namespace troupe::tcdiff {

// How the C dancers of a frame are fused into one group agent (Fusion Projection, Fig. 3).
enum class FusionMode {
  kPaper,          // one MLP over the C dancers side by side: fixed C, as published
  kCountAgnostic,  // a shared MLP over [dancer, group mean]: one model serves any C
};

struct TcdiffConfig {
  // Data.
  int64_t frame_dim = 151;    // the per-dancer frame vector (motion/representation.h)
  int64_t window = 120;       // L, motion frames per sample (the official code uses 150)
  int64_t music_dim = 35;     // 35 for the paper's features, 876 for the official 438-d packed 2:1
  int64_t dancers = 5;        // C, used by FusionMode::kPaper
  int64_t max_dancers = 10;   // size of the dancer-identity table (count-agnostic mode)

  // Multi-Dancer Transformer.
  int64_t latent_dim = 512;
  int64_t layers = 8;
  int64_t heads = 8;
  int64_t ff_dim = 1024;
  int64_t music_encoder_layers = 2;
  double dropout = 0.1;

  // Fusion Projection.
  FusionMode fusion = FusionMode::kPaper;
  bool use_fusion_projection = true;  // ablation switch (Table 3)
  int64_t fusion_hidden = 1024;

  // Footwork Adaptor: a linear layer and W ConcatSquashLinear layers.
  bool use_footwork_adaptor = true;  // ablation switch (Table 3)
  int64_t csl_layers = 3;            // W
  int64_t csl_dim = 128;             // d_csl
  int64_t context_dim = 512;         // d_ctx

  // Diffusion.
  int64_t diffusion_steps = 1000;  // T, cosine schedule, x0 prediction
  double music_drop_prob = 0.25;   // classifier-free guidance training (sampling: generate::GenerateOptions)
  bool one_stage_baseline = false;  // EDGE-style: the trajectory is noised and denoised too

  // Loss weights (EDGE's, which the official code uses).
  double weight_simple = 0.636;
  double weight_velocity = 2.964;
  double weight_rfk = 0.646;
  double weight_contact = 10.942;

  int64_t head_dim() const { return latent_dim / heads; }
};

// Named presets: "paper" (the defaults above), "small" (d 128, 4 layers) and "tiny" (for tests
// and CPU experiments). Throws troupe::Error for an unknown name.
TcdiffConfig tcdiff_preset(const std::string& name);

}  // namespace troupe::tcdiff
