#include "model/tcdiff/denoiser.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "common/threads.h"
#include "core/error.h"
#include "model/tcdiff/footwork_adaptor.h"

namespace troupe::tcdiff {
namespace {

TcdiffConfig tiny(FusionMode mode, int64_t dancers) {
  auto c = tcdiff_preset("tiny");
  c.fusion = mode;
  c.dancers = dancers;
  c.window = 12;
  return c;
}

torch::Tensor run(Denoiser& model, int64_t B, int64_t C) {
  const auto& c = model->config();
  const auto x = torch::randn({B, C, c.window, c.frame_dim});
  const auto music = torch::randn({B, c.window, c.music_dim});
  const auto t = torch::randint(0, c.diffusion_steps, {B}, torch::kLong);
  const auto keep = torch::tensor(std::vector<uint8_t>(B, 1)).to(torch::kBool);
  return model(x, music, t, keep);
}

TEST(Denoiser, ShapesAndFiniteOutputsInBothFusionModes) {
  torch::manual_seed(0);
  for (auto mode : {FusionMode::kPaper, FusionMode::kCountAgnostic})
    for (int64_t C = 2; C <= 5; ++C) {
      Denoiser model(tiny(mode, C));
      const auto y = run(model, 2, C);
      ASSERT_EQ(y.sizes(), (std::vector<int64_t>{2, C, 12, 151}));
      EXPECT_TRUE(torch::isfinite(y).all().item<bool>());
    }
}

// A sampler projects the music rows of the cross-attention memory once (cache_music_keys_values);
// x0 must be what the uncached denoiser gives, with padding dancers and both guidance branches.
TEST(Denoiser, CachedMusicKeysAndValuesGiveTheSameX0) {
  torch::manual_seed(3);
  Denoiser model(tiny(FusionMode::kCountAgnostic, 0));
  model->eval();
  torch::NoGradGuard no_grad;
  const auto& c = model->config();
  const auto x = torch::randn({2, 3, c.window, c.frame_dim}), music = torch::randn({2, c.window, c.music_dim});
  const auto t = torch::tensor({7, 400}, torch::kLong), keep = torch::tensor({true, false});
  const auto present = torch::tensor({true, true, false, true, true, true}).view({2, 3});
  auto encoded = model->encode_music(music, keep);
  const auto plain = model->denoise(x, encoded, t, present);
  model->cache_music_keys_values(encoded);
  ASSERT_EQ(encoded.cross_keys_values.size(), static_cast<size_t>(c.layers));
  const auto cached = model->denoise(x, encoded, t, present);
  EXPECT_TRUE(torch::allclose(cached, plain, 1e-5, 1e-5)) << (cached - plain).abs().max();
  const auto other_time = model->denoise(x, encoded, torch::tensor({900, 3}, torch::kLong), present);
  EXPECT_GT((other_time - cached).abs().max().item<float>(), 1e-3);  // the time tokens still count
}

// x_t of two samples of three dancers (the first sample's third one padding) shared by the two
// guidance branches' 2 B = 4 rows of conditions, in the paper's fusion, in inference.
class SharedXt : public ::testing::Test {
 protected:
  SharedXt() {
    torch::manual_seed(5);
    model = Denoiser(tiny(FusionMode::kPaper, 3));
    model->eval();
    const auto& c = model->config();
    x = torch::randn({2, 3, c.window, c.frame_dim});
    music = torch::randn({2, c.window, c.music_dim});
  }
  // Both branches' music: the samples' own, then none.
  EncodedMusic guidance_music(const torch::Tensor& music_rows) {
    return model->encode_music(music_rows, torch::tensor({true, true, false, false}));
  }

  torch::NoGradGuard no_grad;
  Denoiser model{nullptr};
  torch::Tensor x, music;
  const torch::Tensor present = torch::tensor({true, true, false, true, true, true}).view({2, 3});
};

// Denoising the shared x_t once for the 2 B rows of conditions equals denoising it repeated,
// with padding dancers, cached music and not.
TEST_F(SharedXt, EqualsTheRepeatedXt) {
  const auto t = torch::tensor({250, 250, 250, 250}, torch::kLong);
  auto encoded = guidance_music(torch::cat({music, music}));
  for (const bool cached : {false, true}) {
    if (cached) model->cache_music_keys_values(encoded);
    const auto shared = model->denoise(x, encoded, t, present);
    const auto repeated = model->denoise(torch::cat({x, x}), encoded, t, torch::cat({present, present}));
    ASSERT_EQ(shared.sizes(), repeated.sizes());
    EXPECT_TRUE(torch::allclose(shared, repeated, 1e-5, 1e-5)) << (shared - repeated).abs().max();
    // The branches do differ: the second group of rows had no music.
    EXPECT_GT((shared.narrow(0, 0, 2) - shared.narrow(0, 2, 2)).abs().max().item<float>(), 1e-3);
  }
  EXPECT_THROW(model->denoise(x, encoded, t.narrow(0, 0, 3), present), c10::Error);  // 3 rows of t for 4 of music
}

// In CPU inference the condition rows after the shared part split over the threads, one share
// each (model::map_batch_per_thread): every thread count gives the one-thread x0, with cached
// music keys and values and not, rows of different times and music.
TEST_F(SharedXt, RowsSplitOverThreadsGiveTheOneThreadX0) {
  const auto t = torch::tensor({250, 40, 250, 900}, torch::kLong);
  auto encoded = guidance_music(torch::cat({music, torch::randn_like(music)}));
  for (const bool cached : {false, true}) {
    if (cached) model->cache_music_keys_values(encoded);
    torch::Tensor one_thread;
    {
      const testing::ThreadCount threads(1);
      one_thread = model->denoise(x, encoded, t, present);
    }
    for (int threads : {2, 4}) {
      const testing::ThreadCount guard(threads);
      const auto split = model->denoise(x, encoded, t, present);
      EXPECT_TRUE(torch::allclose(split, one_thread, 1e-5, 1e-5))
          << threads << " threads, cached " << cached << ": " << (split - one_thread).abs().max();
    }
  }
}

TEST(Denoiser, CountAgnosticModelServesAnyDancerCount) {
  torch::manual_seed(1);
  Denoiser model(tiny(FusionMode::kCountAgnostic, 0));
  for (int64_t C : {1, 2, 6, 10}) EXPECT_EQ(run(model, 1, C).size(1), C);
  EXPECT_THROW(run(model, 1, 11), Error);
}

TEST(Denoiser, PaperFusionRejectsAnotherDancerCount) {
  Denoiser model(tiny(FusionMode::kPaper, 3));
  EXPECT_THROW(run(model, 1, 4), Error);
}

TEST(Denoiser, FusionProjectionMixesDancers) {
  // With fusion, dancer 0's output depends on dancer 1's input; without it (and without the
  // group-level attention, i.e. zero layers) it would not. Checks the group agent is real.
  torch::manual_seed(2);
  auto c = tiny(FusionMode::kCountAgnostic, 2);
  c.layers = 0;
  c.use_footwork_adaptor = false;
  for (bool fusion : {true, false}) {
    c.use_fusion_projection = fusion;
    Denoiser model(c);
    model->eval();
    auto x = torch::randn({1, 2, 12, 151});
    const auto music = torch::randn({1, 12, c.music_dim});
    const auto t = torch::tensor({5}, torch::kLong), keep = torch::tensor({true});
    const auto before = model(x, music, t, keep);
    x[0][1] += 1.0;
    const auto after = model(x, music, t, keep);
    const bool dancer0_changed = !torch::allclose(before[0][0], after[0][0]);
    EXPECT_EQ(dancer0_changed, fusion);
  }
}

// Eq. 6's context is to_context of the concatenation [time ; music ; embedded displacement]:
// the adaptor, which sums the blocks instead, gives what the concatenation gives.
TEST(FootworkAdaptor, ContextIsTheLinearLayerOfTheConcatenation) {
  torch::manual_seed(4);
  auto c = tiny(FusionMode::kCountAgnostic, 3);
  FootworkAdaptor adaptor(c);
  const int64_t d = c.latent_dim;
  const auto raw = torch::randn({2, 3, 12, 151}), trajectory = torch::randn({2, 3, 12, 2});
  const auto time = torch::randn({2, d}), music = torch::randn({2, 12, d});
  auto p = adaptor->named_parameters();
  const auto displacement = torch::cat({torch::zeros({2, 3, 1, 2}), torch::diff(trajectory, 1, 2)}, 2);
  namespace F = torch::nn::functional;
  const auto context = F::linear(
      torch::cat({time.view({2, 1, 1, d}).expand({-1, 3, 12, -1}), music.unsqueeze(1).expand({-1, 3, -1, -1}),
                  F::linear(displacement, p["displacement_embedding.weight"], p["displacement_embedding.bias"])},
                 -1),
      p["to_context.weight"], p["to_context.bias"]);
  auto h = F::linear(raw, p["input.weight"], p["input.bias"]);
  for (int64_t i = 0; i < c.csl_layers; ++i) {
    const auto layer = "layers." + std::to_string(i) + ".";
    h = F::linear(h, p[layer + "layer.weight"], p[layer + "layer.bias"]) *
            torch::sigmoid(F::linear(context, p[layer + "gate.weight"], p[layer + "gate.bias"])) +
        F::linear(context, p[layer + "bias.weight"]);
    if (i + 1 < c.csl_layers) h = torch::leaky_relu(h, 0.01);
  }
  const auto channels = torch::tensor(lower_body_channels(), torch::kLong);
  const auto expected = raw.index_copy(-1, channels, (raw + h).index_select(-1, channels));
  const auto x0 = adaptor(raw, time, music, trajectory);
  EXPECT_TRUE(torch::allclose(x0, expected, 1e-5, 1e-5)) << (x0 - expected).abs().max();
}

TEST(FootworkAdaptor, ReplacesOnlyTheLowerBodyAndReadsDisplacements) {
  torch::manual_seed(3);
  auto c = tiny(FusionMode::kCountAgnostic, 2);
  FootworkAdaptor adaptor(c);
  const auto raw = torch::randn({1, 2, 12, 151});
  const auto time = torch::randn({1, c.latent_dim}), music = torch::randn({1, 12, c.latent_dim});
  const auto trajectory = torch::randn({1, 2, 12, 2});
  const auto out = adaptor(raw, time, music, trajectory);

  const auto lower = lower_body_channels();
  ASSERT_EQ(lower.size(), 59u);
  EXPECT_EQ(std::count(lower.begin(), lower.end(), 4) + std::count(lower.begin(), lower.end(), 5), 0)
      << "the given trajectory is not a lower-body output";
  auto upper_mask = torch::ones({151}, torch::kBool);
  upper_mask.index_put_({torch::tensor(lower)}, false);
  EXPECT_TRUE(torch::equal(out.index({"...", upper_mask}), raw.index({"...", upper_mask})));
  EXPECT_FALSE(torch::allclose(out.index({"...", torch::tensor(lower)}), raw.index({"...", torch::tensor(lower)})));
  // It conditions on displacement, not position: moving a dancer's whole path changes nothing.
  const auto shifted = adaptor(raw, time, music, trajectory + torch::tensor({0.3f, -0.2f}));
  EXPECT_TRUE(torch::allclose(shifted, out, 1e-6, 1e-6));
  auto bent = trajectory.clone();
  bent[0][0][6] += 0.5;
  EXPECT_FALSE(torch::allclose(adaptor(raw, time, music, bent), out));
}

TEST(Denoiser, ParameterCountsCoverEveryPart) {
  Denoiser model(tiny(FusionMode::kPaper, 3));
  const auto counts = model->parameter_counts();
  int64_t total = 0;
  for (const auto& p : model->parameters()) total += p.numel();
  int64_t sum = 0;
  for (const auto& [name, n] : counts)
    if (name.find("(in the transformer)") == std::string::npos) sum += n;
  EXPECT_EQ(sum, total);
  EXPECT_GT(counts.at("fusion_projection"), 0);
  EXPECT_GT(counts.at("footwork_adaptor (in the transformer)"), 0);
}

}  // namespace
}  // namespace troupe::tcdiff
