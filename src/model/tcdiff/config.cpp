#include "model/tcdiff/config.h"

#include "core/error.h"

namespace troupe::tcdiff {

double min_weight_count(const TcdiffConfig& c) {
  const auto n = [](int64_t v) { return static_cast<double>(v); };
  const double d = n(c.latent_dim), ff = n(c.ff_dim), frame = n(c.frame_dim);
  const double attention = 4 * d * d, feed_forward = 2 * d * ff, film = 2 * d * d;
  double count = 2 * frame * d + n(c.max_dancers) * d;                              // in and out, identity
  count += n(c.music_dim) * d + d * d + n(c.music_encoder_layers) * (attention + feed_forward) + 2 * d * d;
  count += 4 * d * d + 4 * d * d + 8 * d * d;                                        // time MLP and its two heads
  count += n(c.layers) * (2 * attention + feed_forward + 3 * film);                  // decoder blocks
  if (c.use_fusion_projection) {
    const double h = n(c.fusion_hidden);
    const double in = c.fusion == FusionMode::kPaper ? n(c.dancers) * d : 2 * d;
    const double out = c.fusion == FusionMode::kPaper ? n(c.dancers) * d : d;
    count += in * h + h * h + h * out;
  }
  if (c.use_footwork_adaptor) {
    const double csl = n(c.csl_dim), context = n(c.context_dim);
    count += 2 * d + 3 * d * context + frame * csl;
    // csl_layers layers, the last one out to the frame: in closed form, since a crafted file's
    // count (4.3 billion) made a loop over them take 20 s (found by fuzz_model_file).
    if (c.csl_layers >= 1) count += (n(c.csl_layers - 1) * csl + frame) * (csl + 2 * context);
  }
  return count;
}

TcdiffConfig tcdiff_preset(const std::string& name) {
  TcdiffConfig c;
  if (name == "paper") return c;
  if (name == "small") {
    c.latent_dim = 128;
    c.layers = 4;
    c.heads = 4;
    c.ff_dim = 256;
    c.fusion_hidden = 256;
    c.csl_dim = 64;
    c.context_dim = 128;
    return c;
  }
  if (name == "tiny") {
    c.window = 32;
    c.latent_dim = 32;
    c.layers = 2;
    c.heads = 2;
    c.ff_dim = 64;
    c.music_encoder_layers = 1;
    c.fusion_hidden = 64;
    c.csl_dim = 16;
    c.context_dim = 32;
    c.diffusion_steps = 100;
    return c;
  }
  throw Error("unknown model config '" + name + "' (choose tiny, small or paper)");
}

}  // namespace troupe::tcdiff
