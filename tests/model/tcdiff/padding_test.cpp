// Padding dancers in the denoiser (a padded cache, `troupe data prepare --pad-to`): whatever
// they hold, real dancers' outputs stay the same in both fusion modes (the paper's MLP mixes
// the dancer slots, so padding is zeroed before it); an all-true mask is the unmasked path.
#include <gtest/gtest.h>

#include "common/error_of.h"
#include "common/padding.h"
#include "model/tcdiff/denoiser.h"

namespace troupe::tcdiff {
namespace {
using testing::mixed_mask;
using testing::real_only;
using testing::with_other_padding;

Denoiser tiny_model(FusionMode mode, uint64_t seed) {
  auto c = tcdiff_preset("tiny");
  c.fusion = mode;
  c.dancers = 4;
  c.window = 12;
  torch::manual_seed(seed);
  Denoiser model(c);
  model->eval();  // no dropout
  return model;
}

struct Inputs {
  torch::Tensor x, music, t, keep;
};

Inputs random_inputs(const TcdiffConfig& c, int64_t B, int64_t C) {
  return {torch::randn({B, C, c.window, c.frame_dim}), torch::randn({B, c.window, c.music_dim}),
          torch::randint(0, c.diffusion_steps, {B}, torch::kLong), torch::tensor({true, false}).narrow(0, 0, B)};
}

TEST(DenoiserPadding, RealDancersOutputsIgnoreThePaddingInBothFusionModes) {
  torch::NoGradGuard no_grad;
  for (const auto mode : {FusionMode::kPaper, FusionMode::kCountAgnostic}) {
    auto model = tiny_model(mode, 1);
    const auto present = mixed_mask();
    const Inputs in = random_inputs(model->config(), 2, 4);
    const auto repadded_x = with_other_padding(in.x, present);
    const auto y = model(in.x, in.music, in.t, in.keep, present);
    const auto repadded = model(repadded_x, in.music, in.t, in.keep, present);
    EXPECT_TRUE(torch::equal(real_only(y, present), real_only(repadded, present)))
        << "fusion mode " << static_cast<int>(mode);
    EXPECT_TRUE(torch::isfinite(y).all().item<bool>());
    // Without the mask the padding reaches the real dancers (so this test can fail).
    EXPECT_FALSE(torch::allclose(real_only(model(in.x, in.music, in.t, in.keep), present),
                                 real_only(model(repadded_x, in.music, in.t, in.keep), present)));
  }
}

TEST(DenoiserPadding, CountAgnosticRealDancersEqualThoseWithoutThePadding) {
  torch::NoGradGuard no_grad;
  auto model = tiny_model(FusionMode::kCountAgnostic, 2);
  const Inputs in = random_inputs(model->config(), 1, 4);
  const auto three_real = torch::tensor({true, true, true, false}).view({1, 4});
  const auto padded = model(in.x, in.music, in.t, in.keep, three_real).narrow(1, 0, 3);
  const auto alone = model(in.x.narrow(1, 0, 3), in.music, in.t, in.keep);
  EXPECT_TRUE(torch::allclose(padded, alone, 1e-5, 1e-5)) << (padded - alone).abs().max().item<double>();
}

TEST(DenoiserPadding, AnAllTrueMaskIsTheUnmaskedPathExactly) {
  torch::NoGradGuard no_grad;
  for (const auto mode : {FusionMode::kPaper, FusionMode::kCountAgnostic}) {
    auto model = tiny_model(mode, 3);
    const Inputs in = random_inputs(model->config(), 2, 4);
    EXPECT_TRUE(torch::equal(model(in.x, in.music, in.t, in.keep),
                             model(in.x, in.music, in.t, in.keep, torch::ones({2, 4}, torch::kBool))))
        << "fusion mode " << static_cast<int>(mode);
  }
}

TEST(DenoiserPadding, AMaskWithoutARealDancerIsAnError) {
  auto model = tiny_model(FusionMode::kPaper, 4);
  const Inputs in = random_inputs(model->config(), 2, 4);
  const auto nobody = torch::tensor({true, false, false, false, false, false, false, false}).view({2, 4});
  EXPECT_NE(troupe::testing::error_of([&] { model(in.x, in.music, in.t, in.keep, nobody); })
                .find("denoiser input: every sample needs at least one real"),
            std::string::npos);
}

}  // namespace
}  // namespace troupe::tcdiff
