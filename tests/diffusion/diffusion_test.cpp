#include "diffusion/trajectory_diffusion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numeric>

#include "common/padding.h"
#include "core/error.h"
#include "diffusion/precision.h"
#include "motion/representation.h"

namespace troupe::diffusion {
namespace {
using torch::indexing::Slice;

tcdiff::TcdiffConfig tiny_config(int64_t window) {
  auto c = tcdiff::tcdiff_preset("tiny");
  c.fusion = tcdiff::FusionMode::kCountAgnostic;
  c.window = window;
  c.dropout = 0.0;
  return c;
}

// Two dancers circling the origin while swinging their limbs: a smooth, known clip.
torch::Tensor synthetic_clip_metric(int64_t dancers, int64_t frames) {
  const auto t = torch::arange(frames, torch::kFloat64) / 30.0;
  std::vector<torch::Tensor> clips;
  for (int64_t d = 0; d < dancers; ++d) {
    auto poses = torch::zeros({frames, 24, 3}, torch::kFloat64);
    poses.index_put_({Slice(), 0, 0}, M_PI / 2);  // stand up in Z-up
    for (int64_t j : {1, 2, 4, 5, 16, 17, 18, 19})
      poses.index_put_({Slice(), j, j % 3}, 0.6 * torch::sin(2 * M_PI * t + 0.7 * j + d));
    const double phase = 2 * M_PI * d / dancers;
    const auto angle = 0.8 * t + phase;
    const auto trans = torch::stack({1.5 * torch::cos(angle), 1.5 * torch::sin(angle), 0.9 + 0.03 * torch::sin(6 * t)}, -1);
    clips.push_back(motion::encode_motion({poses, trans}));
  }
  return torch::stack(clips).to(torch::kFloat32);  // (C, S, 151)
}

struct Fixture {
  torch::Tensor metric, x0, music;
  motion::Normalizer normalizer;
  Fixture(int64_t dancers, int64_t frames, int64_t music_dim) {
    torch::manual_seed(11);
    metric = synthetic_clip_metric(dancers, frames);
    normalizer = motion::Normalizer::fit(metric);
    x0 = normalizer.normalize(metric).unsqueeze(0);  // (1, C, S, 151)
    music = torch::randn({1, frames, music_dim});
  }
  torch::Tensor trajectory() const { return x0.index({"...", Slice(4, 6)}); }
};

TEST(TrajectoryDiffusion, SampleRootPathEqualsTheGivenTrajectoryExactly) {
  const Fixture f(3, 16, 35);
  torch::manual_seed(1);
  TrajectoryDiffusion diffusion(tcdiff::Denoiser(tiny_config(16)), f.normalizer);
  diffusion.denoiser()->eval();
  const auto sample = diffusion.sample(f.music, f.trajectory(), DdimOptions{5, 1.0}, 2.0);
  ASSERT_EQ(sample.sizes(), f.x0.sizes());
  EXPECT_TRUE(torch::equal(sample.index({"...", Slice(4, 6)}), f.trajectory()));
  EXPECT_TRUE(torch::isfinite(sample).all().item<bool>());
}

TEST(TrajectoryDiffusion, InpaintingPullsThePrefixToTheKnownFramesAndChangesTheRest) {
  const Fixture f(2, 16, 35);
  torch::manual_seed(1);
  TrajectoryDiffusion diffusion(tcdiff::Denoiser(tiny_config(16)), f.normalizer);
  diffusion.denoiser()->eval();
  const auto known = f.x0.narrow(2, 0, 8);
  torch::manual_seed(5);
  const auto free = diffusion.sample(f.music, f.trajectory(), DdimOptions{5, 1.0}, 2.0);
  torch::manual_seed(5);
  const auto inpainted = diffusion.sample(f.music, f.trajectory(), DdimOptions{5, 1.0}, 2.0, Inpainting{known, {}});
  const auto distance_to_known = [&](const torch::Tensor& x) { return (x.narrow(2, 0, 8) - known).abs().mean().item<double>(); };
  EXPECT_LT(distance_to_known(inpainted), distance_to_known(free));
  EXPECT_TRUE(torch::equal(inpainted.index({"...", Slice(4, 6)}), f.trajectory()));
  // The model sees the known frames at every step, so the free frames differ from a free sample.
  EXPECT_FALSE(torch::allclose(inpainted.narrow(2, 8, 8), free.narrow(2, 8, 8)));
  EXPECT_THROW(diffusion.sample(f.music, f.trajectory(), DdimOptions{5, 1.0}, 2.0, Inpainting{f.x0.narrow(3, 0, 10), {}}), Error);
}

// A mask keeps any part: here dancer 1 whole and dancer 0's first half. The kept part stays
// near the known values and the free part (dancer 0's second half) is the model's.
TEST(TrajectoryDiffusion, MaskedInpaintingKeepsWhatTheMaskSays) {
  const Fixture f(2, 16, 35);
  torch::manual_seed(1);
  TrajectoryDiffusion diffusion(tcdiff::Denoiser(tiny_config(16)), f.normalizer);
  diffusion.denoiser()->eval();
  auto keep = torch::zeros({1, 2, 16, 1}, torch::kBool);
  keep.index_put_({0, 1}, true);
  keep.index_put_({0, 0, Slice(0, 8)}, true);
  const auto sample_with = [&](const Inpainting& known) {
    torch::manual_seed(5);
    return diffusion.sample(f.music, f.trajectory(), DdimOptions{5, 1.0}, 2.0, known);
  };
  const auto free = sample_with({}), masked = sample_with({f.x0, keep});
  const auto error = [&](const torch::Tensor& x, int64_t dancer, int64_t first) {
    return (x.select(1, dancer).narrow(1, first, 8) - f.x0.select(1, dancer).narrow(1, first, 8)).abs().mean().item<double>();
  };
  EXPECT_LT(error(masked, 1, 0), error(free, 1, 0));
  EXPECT_LT(error(masked, 1, 8), error(free, 1, 8));
  EXPECT_LT(error(masked, 0, 0), error(free, 0, 0));
  EXPECT_FALSE(torch::allclose(masked.select(1, 0).narrow(1, 8, 8), free.select(1, 0).narrow(1, 8, 8)));

  auto prefix_mask = torch::zeros({1, 1, 16, 1}, torch::kBool);
  prefix_mask.narrow(2, 0, 8).fill_(true);
  EXPECT_THROW(sample_with({f.x0.narrow(2, 0, 8), prefix_mask}), Error);  // a mask needs the whole window
}

TEST(TrajectoryDiffusion, QSampleKeepsTheTrajectoryCleanUnlessOneStage) {
  const Fixture f(2, 16, 35);
  auto config = tiny_config(16);
  const auto t = torch::tensor({50}, torch::kLong);
  const auto noise = torch::randn_like(f.x0);
  TrajectoryDiffusion two_stage(tcdiff::Denoiser(config), f.normalizer);
  EXPECT_TRUE(torch::equal(two_stage.q_sample(f.x0, t, noise).index({"...", Slice(4, 6)}), f.trajectory()));
  config.one_stage_baseline = true;
  TrajectoryDiffusion one_stage(tcdiff::Denoiser(config), f.normalizer);
  EXPECT_FALSE(torch::allclose(one_stage.q_sample(f.x0, t, noise).index({"...", Slice(4, 6)}), f.trajectory()));
}

TEST(TrajectoryDiffusion, GuidanceWeightOneIsTheConditionalBranchAndBatchingChangesNothing) {
  const Fixture f(2, 16, 35);
  torch::manual_seed(2);
  TrajectoryDiffusion diffusion(tcdiff::Denoiser(tiny_config(16)), f.normalizer);
  auto& model = diffusion.denoiser();
  model->eval();
  torch::NoGradGuard no_grad;
  const auto x_t = torch::randn_like(f.x0);
  const auto t = torch::tensor({40}, torch::kLong);
  const auto conditional = model(x_t, f.music, t, torch::tensor({true}));
  const auto unconditional = model(x_t, f.music, t, torch::tensor({false}));
  EXPECT_FALSE(torch::allclose(conditional, unconditional)) << "the music must matter";
  const auto guidance_music = diffusion.encode_for_guidance(f.music);
  EXPECT_TRUE(torch::allclose(diffusion.guided_x0(x_t, guidance_music, 40, 1.0), conditional, 1e-5, 1e-5));
  EXPECT_TRUE(torch::allclose(diffusion.guided_x0(x_t, guidance_music, 40, 2.0),
                              unconditional + 2.0 * (conditional - unconditional), 1e-5, 1e-5));
}

TEST(Losses, RfkIsInvariantToACommonRootTranslation) {
  const Fixture f(2, 16, 35);
  auto shifted_metric = f.metric.clone();
  shifted_metric.index({"...", Slice(4, 7)}) += torch::tensor({0.7f, -0.4f, 0.1f});
  const auto normalizer = motion::Normalizer::fit(torch::cat({f.metric, shifted_metric}));
  const auto a = normalizer.normalize(f.metric), b = normalizer.normalize(shifted_metric);
  const auto config = tiny_config(16);
  EXPECT_LT(motion_losses(a, b, normalizer, config).rfk.item<double>(), 1e-9);
  EXPECT_GT(motion_losses(a, b, normalizer, config).simple.item<double>(), 1e-3);
  // ...but not to a change of pose.
  auto bent = f.metric.clone();
  bent.index({"...", Slice(7 + 6 * 4, 7 + 6 * 5)}) *= 0.5;  // left knee
  EXPECT_GT(motion_losses(a, normalizer.normalize(bent), normalizer, config).rfk.item<double>(), 1e-6);
}

TEST(Losses, ContactLossIsZeroForStillFeetAndPositiveForSliding) {
  auto poses = torch::zeros({8, 24, 3}, torch::kFloat64);
  poses.index_put_({Slice(), 0, 0}, M_PI / 2);
  const auto still_trans = torch::tensor({0.0, 0.0, 0.9}, torch::kFloat64).expand({8, 3});
  const auto slide_trans = still_trans + torch::arange(8, torch::kFloat64).unsqueeze(1) * torch::tensor({0.05, 0.0, 0.0},
                                                                                                        torch::kFloat64);
  auto still = motion::encode_motion({poses, still_trans}).to(torch::kFloat32).unsqueeze(0);
  auto sliding = motion::encode_motion({poses, slide_trans}).to(torch::kFloat32).unsqueeze(0);
  sliding.index({"...", Slice(0, 4)}) = 1.0f;  // claims contact while sliding
  auto data = torch::cat({still, sliding});
  data.index_put_({0, 0, Slice(0, 4)}, 0.0f);  // so the fitted contact range is {0, 1}
  const auto normalizer = motion::Normalizer::fit(data);
  const auto config = tiny_config(8);
  const auto s = normalizer.normalize(still), m = normalizer.normalize(sliding);
  EXPECT_EQ(motion_losses(s, s, normalizer, config).contact.item<double>(), 0.0);
  EXPECT_GT(motion_losses(m, m, normalizer, config).contact.item<double>(), 1e-4);
}

// Padding dancers (a padded cache): every loss term is the mean over the real dancers alone,
// whatever the padding holds; an all-true mask gives the unmasked terms exactly.
TEST(Losses, PaddingDancersCountNowhere) {
  const Fixture f(3, 16, 35);
  const auto config = tiny_config(16);
  const auto target = f.x0;                                    // (1, 3, 16, 151)
  const auto predicted = (f.x0 + 0.1 * torch::randn_like(f.x0)).clamp(-1, 1);
  const auto two_real = torch::tensor({true, true, false}).view({1, 3});
  const auto terms = [](const MotionLosses& l) {
    return std::vector<double>{l.simple.item<double>(), l.velocity.item<double>(), l.rfk.item<double>(),
                               l.contact.item<double>(), l.total.item<double>()};
  };
  const auto masked = terms(motion_losses(predicted, target, f.normalizer, config, two_real));
  const auto repadded = terms(motion_losses(testing::with_other_padding(predicted, two_real).clamp(-1, 1),
                                            testing::with_other_padding(target, two_real).clamp(-1, 1), f.normalizer,
                                            config, two_real));
  EXPECT_EQ(masked, repadded);
  const auto real = terms(motion_losses(predicted.narrow(1, 0, 2), target.narrow(1, 0, 2), f.normalizer, config));
  for (size_t i = 0; i < real.size(); ++i) EXPECT_NEAR(masked[i], real[i], 1e-6 * (1 + std::abs(real[i]))) << i;
  EXPECT_EQ(terms(motion_losses(predicted, target, f.normalizer, config)),
            terms(motion_losses(predicted, target, f.normalizer, config, torch::ones({1, 3}, torch::kBool))));
}

// A padded sample: the real dancers' motion is the same whatever path the padding dancer is
// given (same seed, so the same noise), and everything stays finite.
TEST(TrajectoryDiffusion, PaddedSampleKeepsTheRealDancersWhateverThePaddingFollows) {
  const Fixture f(3, 16, 35);
  auto config = tiny_config(16);
  config.fusion = tcdiff::FusionMode::kPaper;
  config.dancers = 3;
  torch::manual_seed(1);
  TrajectoryDiffusion diffusion(tcdiff::Denoiser(config), f.normalizer);
  diffusion.denoiser()->eval();
  const auto two_real = torch::tensor({true, true, false}).view({1, 3});
  const auto sample_along = [&](const torch::Tensor& trajectory) {
    torch::manual_seed(5);
    return diffusion.sample(f.music, trajectory, DdimOptions{4, 1.0}, 2.0, {}, two_real);
  };
  const auto sample = sample_along(f.trajectory());
  const auto other = sample_along(testing::with_other_padding(f.trajectory(), two_real));
  EXPECT_TRUE(torch::equal(sample.narrow(1, 0, 2), other.narrow(1, 0, 2)));
  EXPECT_TRUE(torch::isfinite(sample).all().item<bool>());
}

TEST(TrajectoryDiffusion, TinyModelOverfitsOneClipAndItsSampleReproducesIt) {
  torch::set_num_threads(1);  // tiny tensors: threads cost more than they give
  const Fixture f(2, 16, 35);
  torch::manual_seed(3);
  TrajectoryDiffusion diffusion(tcdiff::Denoiser(tiny_config(16)), f.normalizer);
  torch::optim::AdamW optimizer(diffusion.denoiser()->parameters(), torch::optim::AdamWOptions(3e-3).weight_decay(0));
  const auto batch_x0 = f.x0.expand({8, -1, -1, -1}).contiguous();
  const auto batch_music = f.music.expand({8, -1, -1}).contiguous();
  std::vector<double> losses;
  for (int step = 0; step < 300; ++step) {
    optimizer.zero_grad();
    auto loss = diffusion.training_losses(batch_x0, batch_music).total;
    loss.backward();
    optimizer.step();
    losses.push_back(loss.item<double>());
  }
  const auto mean = [](auto begin, auto end) { return std::accumulate(begin, end, 0.0) / std::distance(begin, end); };
  const double first = mean(losses.begin(), losses.begin() + 20), last = mean(losses.end() - 20, losses.end());
  std::cout << "[ loss     ] " << first << " -> " << last << "\n";
  EXPECT_GT(first / last, 10.0) << "loss " << first << " -> " << last;

  diffusion.denoiser()->eval();
  const auto sample = diffusion.sample(f.music, f.trajectory(), DdimOptions{10, 1.0}, 1.0);
  const double error = (sample - f.x0).abs().mean().item<double>();
  std::cout << "[ sample   ] mean abs error " << error << "\n";
  EXPECT_LT(error, 0.03) << "mean abs error in normalized units";
}

TEST(Precision, Bf16SampleStaysCloseToFp32AndLeavesTheModelFp32) {
  const Fixture f(2, 16, 35);
  torch::manual_seed(6);
  tcdiff::Denoiser model(tiny_config(16));
  model->eval();
  EXPECT_EQ(denoiser_in(model, Precision::kFp32).ptr(), model.ptr());
  TrajectoryDiffusion fp32(model, f.normalizer), bf16(model, f.normalizer, Precision::kBf16);
  const auto sample_with = [&](TrajectoryDiffusion& diffusion, int64_t steps) {
    torch::manual_seed(8);
    return diffusion.sample(f.music, f.trajectory(), DdimOptions{steps, 1.0}, 2.0);
  };
  const auto reference = sample_with(fp32, 10), fast = sample_with(bf16, 10);
  for (const auto& p : model->parameters()) ASSERT_EQ(p.scalar_type(), torch::kFloat32);
  ASSERT_EQ(fast.scalar_type(), torch::kFloat32);
  EXPECT_TRUE(torch::equal(fast.index({"...", Slice(4, 6)}), f.trajectory())) << "the path stays exact in fp32";
  const double relative = ((fast - reference).norm() / reference.norm()).item<double>();
  std::cout << "[ bf16     ] relative error of the sample " << relative << "\n";
  EXPECT_GT(relative, 0.0) << "the first nine steps must really run in bf16";
  EXPECT_LT(relative, 0.05);
  EXPECT_TRUE(torch::equal(sample_with(bf16, 1), sample_with(fp32, 1))) << "the last step runs in fp32";
}

// Making the bf16 copy draws no random numbers: its sample sees the noise the fp32 sample of the
// same seed sees.
TEST(Precision, TheBf16CopyLeavesTheRandomStreamAlone) {
  tcdiff::Denoiser model(tiny_config(16));
  torch::manual_seed(3);
  const auto expected = torch::rand({8});
  torch::manual_seed(3);
  denoiser_in(model, Precision::kBf16);
  EXPECT_TRUE(torch::equal(torch::rand({8}), expected));
}

TEST(Precision, NamesParse) {
  EXPECT_EQ(parse_precision("bf16"), Precision::kBf16);
  EXPECT_EQ(precision_name(parse_precision("fp32")), "fp32");
  EXPECT_THROW(parse_precision("fp16"), Error);
}

}  // namespace
}  // namespace troupe::diffusion
