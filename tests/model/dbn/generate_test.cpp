#include "model/dbn/generate.h"

#include "core/error.h"
#include "dbn_test_util.h"
#include "motion/representation.h"

namespace troupe::dbn {
namespace {
using testing::expect_close;
using testing::random_music;
using testing::random_trajectories;
using testing::tiny_model;

TEST(RollOut, GivesTheRequestedLengthWithoutNaN) {
  auto model = tiny_model();
  const auto& c = model->config();
  const auto formation = torch::rand({2, 3, 2}) * 2 - 1;
  const auto music = random_music(2, 4 * c.window, c);
  for (int64_t frames : {int64_t{1}, int64_t{2}, c.step, c.step + 1, c.window, c.window + 1, 3 * c.window + 5}) {
    const auto out = roll_out(model, formation, music, frames);
    ASSERT_EQ(out.sizes(), (std::vector<int64_t>{2, 3, frames, 2})) << frames;
    EXPECT_TRUE(torch::isfinite(out).all().item<bool>()) << frames;
    EXPECT_TRUE(torch::equal(out.select(2, 0), formation)) << "frame 0 is the seed formation";
    // Until the first prediction (frame `step`) the formation stands still.
    const auto held = std::min(frames, c.step);
    EXPECT_TRUE(torch::equal(out.narrow(2, 0, held), formation.unsqueeze(2).expand({2, 3, held, 2})));
  }
  const auto seed = random_trajectories(2, 3, c.step + 3);
  const auto from_window = roll_out(model, seed, music, 2 * c.window);
  EXPECT_TRUE(torch::equal(from_window.narrow(2, 0, seed.size(2)), seed)) << "a seed window is kept";
}

TEST(RollOut, EachStepIsOneForwardOverTheLastWindow) {
  auto model = tiny_model();
  const auto& c = model->config();
  const auto seed = random_trajectories(1, 4, c.window);
  const auto music = random_music(1, 2 * c.window, c);
  const auto out = roll_out(model, seed, music, c.window + c.step);
  const auto expected =
      model->forward(seed, music.narrow(1, 0, c.window + c.step)).narrow(2, c.window - c.step, c.step);
  expect_close(out.narrow(2, c.window, c.step), expected, 1e-6, "frames W .. W+step-1");
}

// Causality end to end: a longer song does not change what came before, and the music past the
// requested length (padding or real) is never read.
TEST(RollOut, AShorterRollOutIsAPrefixOfALongerOne) {
  auto model = tiny_model();
  const auto& c = model->config();
  const auto formation = torch::rand({1, 5, 2}) * 2 - 1;
  const auto music = random_music(1, 3 * c.window, c);
  const int64_t shorter = 2 * c.window + 3;
  const auto long_out = roll_out(model, formation, music, 3 * c.window);
  const auto short_out = roll_out(model, formation, music.narrow(1, 0, shorter), shorter);
  expect_close(short_out, long_out.narrow(2, 0, shorter), 1e-6);
}

TEST(RollOut, IsDeterministicAndRestoresTrainingMode) {
  auto model = tiny_model();
  const auto& c = model->config();
  model->train();
  const auto formation = torch::rand({1, 3, 2});
  const auto music = random_music(1, 3 * c.window, c);
  const auto a = roll_out(model, formation, music, 3 * c.window);
  const auto b = roll_out(model, formation, music, 3 * c.window);
  EXPECT_TRUE(torch::equal(a, b));
  EXPECT_TRUE(model->is_training());
}

TEST(RollOut, RejectsInconsistentInputs) {
  auto model = tiny_model();
  const auto& c = model->config();
  const auto formation = torch::rand({1, 3, 2});
  EXPECT_THROW(roll_out(model, formation, random_music(1, 10, c), 11), Error) << "music too short";
  EXPECT_THROW(roll_out(model, formation, torch::randn({1, 20, c.music_dim + 1}), 20), Error) << "music width";
  EXPECT_THROW(roll_out(model, formation, random_music(2, 20, c), 20), Error) << "batch";
  EXPECT_THROW(roll_out(model, random_trajectories(1, 3, 8), random_music(1, 20, c), 5), Error)
      << "shorter than the seed";
  EXPECT_THROW(roll_out(model, torch::rand({1, 3, 3}), random_music(1, 20, c), 20), Error) << "seed shape";
  EXPECT_THROW(roll_out(model, torch::rand({1, c.max_dancers + 1, 2}), random_music(1, 20, c), 20), Error) << "dancers";
}

TEST(Smoothing, KeepsAStraightLineStraight) {
  const auto c = DbnConfig::paper();  // window 21, order 3
  for (int64_t frames : {int64_t{150}, int64_t{12}, int64_t{2}}) {
    const auto t = torch::arange(frames, torch::kFloat32).view({1, 1, frames, 1});
    const auto velocity = torch::tensor({0.01f, -0.02f}).view({1, 1, 1, 2});
    const auto start = torch::tensor({{-0.5f, 0.2f}, {0.3f, 0.1f}, {0.0f, -0.7f}}).view({1, 3, 1, 2});
    const auto line = start + t * velocity;
    expect_close(smooth_trajectories(line, c), line, 1e-5, std::to_string(frames) + " frames");
  }
}

TEST(Smoothing, RemovesJitter) {
  torch::manual_seed(4);
  const auto c = DbnConfig::paper();
  const auto t = torch::linspace(0, 1, 150).view({1, 1, 150, 1});
  const auto path = torch::cat({torch::sin(3 * t), torch::cos(2 * t)}, -1).expand({1, 2, 150, 2});
  const auto jittery = path + 0.02 * torch::randn({1, 2, 150, 2});
  const double before = (jittery - path).pow(2).mean().item<double>();
  const double after = (smooth_trajectories(jittery, c) - path).pow(2).mean().item<double>();
  EXPECT_LT(after, before / 3);
}

TEST(GenerateTrajectories, SmoothsAndUnnormalizesWithTheCallersNormalizer) {
  auto model = tiny_model();
  const auto& c = model->config();
  const auto formation = torch::rand({1, 3, 2}) * 2 - 1;
  const auto music = random_music(1, 50, c);
  const auto normalized = generate_trajectories(model, formation, music, 50);
  expect_close(normalized, smooth_trajectories(roll_out(model, formation, music, 50), c), 1e-6);

  // x in [-3, 5] m and y in [1, 2] m map to [-1, 1]: metres = (v + 1) / 2 * range + min.
  const auto clamped = normalized.clamp(-1, 1);
  const auto metres = torch::stack({(clamped.select(-1, 0) + 1) * 4 - 3, (clamped.select(-1, 1) + 1) * 0.5 + 1}, -1);
  const auto xy = motion::Normalizer::fit(torch::tensor({{-3.0, 1.0}, {5.0, 2.0}}));
  expect_close(generate_trajectories(model, formation, music, 50, &xy), metres, 1e-5, "2-feature normalizer");

  auto rows = torch::zeros({2, motion::kFrameDim}, torch::kFloat64);
  rows[1].fill_(1.0);
  rows.select(1, motion::kTrajectoryBegin).copy_(torch::tensor({-3.0, 5.0}));
  rows.select(1, motion::kTrajectoryBegin + 1).copy_(torch::tensor({1.0, 2.0}));
  const auto frames151 = motion::Normalizer::fit(rows);
  expect_close(generate_trajectories(model, formation, music, 50, &frames151), metres, 1e-5, "151-d normalizer");

  const auto wrong = motion::Normalizer::fit(torch::rand({4, 3}));
  EXPECT_THROW(generate_trajectories(model, formation, music, 50, &wrong), Error);
}

}  // namespace
}  // namespace troupe::dbn
