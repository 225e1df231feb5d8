#pragma once
// Every hyper-parameter of the trajectory-controllable denoiser and its diffusion, with the
// paper's defaults (TCDiff §3.3 and Implementation Details; the official code's values where
// the paper is silent, tcdiff_reference.md §3).
#include <cstdint>
#include <string>

#include "model/common/config_fields.h"

namespace troupe::tcdiff {

// How the C dancers of a frame are fused into one group agent (Fusion Projection, Fig. 3).
enum class FusionMode {
  kPaper,          // one MLP over the C dancers side by side: fixed C, as published
  kCountAgnostic,  // a shared MLP over [dancer, group mean]: one model serves any C
};

// Every TcdiffConfig field, once: X(type, name, default) (model/common/config_fields.h).
//
// Data: the per-dancer frame vector (motion/representation.h); L motion frames per sample (the
// official code uses 150); music_dim 35 for the paper's features, 876 for the official 438-d
// packed 2:1; C dancers for FusionMode::kPaper, and the dancer-identity table's size for the
// count-agnostic mode.
// Fusion Projection and Footwork Adaptor (a linear layer and W ConcatSquashLinear layers of
// width d_csl, conditioned on a d_ctx context) each have an ablation switch (Table 3).
// Diffusion: T steps of a cosine schedule, x0 prediction; the music is dropped with
// music_drop_prob for classifier-free guidance (its sampling weight: generate::GenerateOptions).
// one_stage_baseline is the EDGE-style model whose trajectory is noised and denoised too.
// Loss weights are EDGE's, which the official code uses.
#define TROUPE_TCDIFF_CONFIG_FIELDS(X)                       \
  X(int64_t, frame_dim, 151)                                 \
  X(int64_t, window, 120) /* L */                            \
  X(int64_t, music_dim, 35)                                  \
  X(int64_t, dancers, 5) /* C */                             \
  X(int64_t, max_dancers, 10)                                \
  X(int64_t, latent_dim, 512) /* Multi-Dancer Transformer */ \
  X(int64_t, layers, 8)                                      \
  X(int64_t, heads, 8)                                       \
  X(int64_t, ff_dim, 1024)                                   \
  X(int64_t, music_encoder_layers, 2)                        \
  X(double, dropout, 0.1)                                    \
  X(FusionMode, fusion, FusionMode::kPaper)                  \
  X(bool, use_fusion_projection, true)                       \
  X(int64_t, fusion_hidden, 1024)                            \
  X(bool, use_footwork_adaptor, true)                        \
  X(int64_t, csl_layers, 3)         /* W */                  \
  X(int64_t, csl_dim, 128)          /* d_csl */              \
  X(int64_t, context_dim, 512)      /* d_ctx */              \
  X(int64_t, diffusion_steps, 1000) /* T */                  \
  X(double, music_drop_prob, 0.25)                           \
  X(bool, one_stage_baseline, false)                         \
  X(double, weight_simple, 0.636)                            \
  X(double, weight_velocity, 2.964)                          \
  X(double, weight_rfk, 0.646)                               \
  X(double, weight_contact, 10.942)

struct TcdiffConfig {
  TROUPE_TCDIFF_CONFIG_FIELDS(TROUPE_CONFIG_MEMBER)

  int64_t head_dim() const { return latent_dim / heads; }
};

TROUPE_CONFIG_VISITOR(TcdiffConfig, TROUPE_TCDIFF_CONFIG_FIELDS)

// A lower bound on a denoiser's weight count (its weight matrices and embedding tables; biases,
// norms and null tokens left out), computed without building it. In double: a crafted config's
// count may pass int64.
double min_weight_count(const TcdiffConfig& config);

// Named presets: "paper" (the defaults above), "small" (d 128, 4 layers) and "tiny" (for tests
// and CPU experiments). Throws troupe::Error for an unknown name.
TcdiffConfig tcdiff_preset(const std::string& name);

}  // namespace troupe::tcdiff
