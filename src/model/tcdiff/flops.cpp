#include "model/tcdiff/flops.h"

namespace troupe::tcdiff {

std::map<std::string, double> denoiser_forward_flops(const TcdiffConfig& c, int64_t dancers) {
  const double S = static_cast<double>(c.window), C = static_cast<double>(dancers), L = S * C, M = S + 2;
  const double d = static_cast<double>(c.latent_dim), F = static_cast<double>(c.music_dim),
               ff = static_cast<double>(c.ff_dim), H = static_cast<double>(c.fusion_hidden),
               frame = static_cast<double>(c.frame_dim), csl = static_cast<double>(c.csl_dim),
               ctx = static_cast<double>(c.context_dim);
  // Multiply-adds of a linear layer applied to `tokens` rows.
  const auto linear = [](double tokens, double in, double out) { return tokens * in * out; };
  // Attention products QK^T and AV for `queries` x `keys` at width d.
  const auto attention = [&](double queries, double keys) { return 2.0 * queries * keys * d; };

  std::map<std::string, double> mac;
  mac["input/output projections"] = linear(L, frame, d) + linear(L, d, frame);
  if (c.use_fusion_projection) {
    const bool paper = c.fusion == FusionMode::kPaper;
    const double rows = paper ? S : L, in = paper ? C * d : 2 * d, out = paper ? C * d : d;
    mac["fusion_projection"] = linear(rows, in, H) + linear(rows, H, H) + linear(rows, H, out);
  }
  const double encoder_layer = linear(S, d, 4 * d) + attention(S, S) + linear(S, d, ff) + linear(S, ff, d);
  mac["music_encoder"] = linear(S, F, d) + linear(S, d, d) + c.music_encoder_layers * encoder_layer;
  const double self_attention = linear(L, d, 4 * d) + attention(L, L);
  const double cross_attention = linear(L, d, 2 * d) + linear(M, d, 2 * d) + attention(L, M);
  const double feed_forward = linear(L, d, ff) + linear(L, ff, d);
  mac["decoder blocks"] = c.layers * (self_attention + cross_attention + feed_forward);
  if (c.use_footwork_adaptor) {
    double csl_layers = 0;
    for (int64_t i = 0; i < c.csl_layers; ++i) {
      const double out = i + 1 == c.csl_layers ? frame : csl;
      csl_layers += linear(L, csl, out) + 2 * linear(L, ctx, out);  // layer, gate and bias
    }
    mac["footwork_adaptor"] = linear(L, 2, d) + linear(L, 3 * d, ctx) + linear(L, frame, csl) + csl_layers;
  }
  std::map<std::string, double> flops;
  double total = 0;
  for (const auto& [part, n] : mac) {
    flops[part] = 2 * n;
    total += 2 * n;
  }
  flops["total"] = total;
  return flops;
}

}  // namespace troupe::tcdiff
