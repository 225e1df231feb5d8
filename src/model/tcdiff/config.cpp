#include "model/tcdiff/config.h"

#include "core/error.h"

namespace troupe::tcdiff {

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
