#include "eval/beat_alignment.h"

#include <gtest/gtest.h>

#include <cmath>

#include "bodies.h"

namespace troupe::eval {
namespace {

constexpr double kFps = 30.0;
constexpr int64_t kFrames = 100, kPeriod = 15, kFirstBeat = 10;
// The motion's speed dips every kPeriod frames starting at kFirstBeat: 10, 25, 40, 55, 70, 85.
const std::vector<int64_t> kMotionBeats = {10, 25, 40, 55, 70, 85};

// A standing body gliding along x whose per-frame displacement p[t] - p[t-1] is
// 0.01 + 0.02 (1 - cos(2π (t - kFirstBeat)/kPeriod)): strict speed minima exactly on kMotionBeats.
torch::Tensor pulsing_body() {
  const auto t = torch::arange(1, kFrames, torch::kFloat64);
  const auto step = 0.01 + 0.02 * (1 - torch::cos(2 * M_PI * (t - kFirstBeat) / kPeriod));
  auto root = torch::zeros({kFrames, 3}, torch::kFloat64);
  root.select(1, 0).slice(0, 1) = step.cumsum(0);
  root.select(1, 2).fill_(0.95);
  return testing::body_zup(testing::arms_down_pose(kFrames), root);
}

std::vector<double> times_of(const std::vector<int64_t>& frames, int64_t shift) {
  std::vector<double> times;
  for (auto f : frames) times.push_back((f + shift) / kFps);
  return times;
}

TEST(BeatFrames, RoundsTimesAndDropsBeatsPastTheMotion) {
  EXPECT_EQ(beat_frames({0.0, 0.5, 1.0 / 30.0 * 2.4, 3.5, 4.0}, kFps, 100), (std::vector<int64_t>{0, 15, 2}));
}

TEST(LocalMinima, AreStrictAndNeverAtTheEnds) {
  const auto x = torch::tensor({0.0, 1.0, 0.5, 2.0, 2.0, 3.0, 1.0, 1.0, 4.0, 0.0}, torch::kFloat64);
  EXPECT_EQ(strict_local_minima(x, 1), (std::vector<int64_t>{2}));  // plateau 6-7 is not strict
  EXPECT_EQ(strict_local_minima(x, 2), (std::vector<int64_t>{}));   // x[0] = 0 is within 2 of index 2
}

TEST(GaussianSmooth, MatchesScipyReflectOnAShortSignal) {
  // scipy.ndimage.gaussian_filter1d([0, 0, 1, 0, 0], 1.0), mode 'reflect', truncate 4: weights
  // w(k) ∝ exp(-k²/2) for |k| <= 4 over the input mirrored as (b a | a b c d e | e d). The mirror
  // maps positions -3 and 7 back onto the impulse at index 2, so output i collects w(2 - i) plus
  // w(-3 - i) or w(7 - i) where that tap lies within the radius (w[k + 4] below is w(k)).
  const auto y = gaussian_smooth(torch::tensor({0.0, 0.0, 1.0, 0.0, 0.0}, torch::kFloat64), 1.0);
  std::vector<double> w(9);
  double total = 0;
  for (int k = -4; k <= 4; ++k) total += (w[k + 4] = std::exp(-0.5 * k * k));
  for (auto& v : w) v /= total;
  const double expected[5] = {w[2] + w[1], w[3] + w[0], w[4], w[5] + w[8], w[6] + w[7]};
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(y[i].item<double>(), expected[i], 1e-12) << "index " << i;
}

TEST(BeatAlignmentFact, MotionBeatsAreTheSpeedMinima) { EXPECT_EQ(fact_motion_beats(pulsing_body(), 5), kMotionBeats); }

TEST(BeatAlignmentFact, OnBeatScoresOneAndShiftedScoresTheGaussian) {
  const auto body = pulsing_body();
  const FactBeatOptions gcd;
  EXPECT_NEAR(beat_alignment_fact(body, beat_frames(times_of(kMotionBeats, 0), kFps, kFrames), gcd), 1.0, 1e-12);
  const double sigma = gcd.sigma;
  EXPECT_NEAR(beat_alignment_fact(body, beat_frames(times_of(kMotionBeats, 2), kFps, kFrames), gcd),
              std::exp(-4.0 / (2 * sigma * sigma)), 1e-12);
  EXPECT_EQ(beat_alignment_fact(body, {}, gcd), 0.0);
}

TEST(BeatAlignmentBailando, ScoresEachMusicBeatWithTheOneFrameOffset) {
  const auto body = pulsing_body();
  const BailandoBeatOptions bailando;
  // Interior beats only: the reflect-mode smoothing bends the signal within 20 frames of the ends.
  const std::vector<int64_t> interior = {25, 40, 55, 70};
  // kv[t] = ‖p[t+1] - p[t]‖ puts each speed dip one index early; Bailando does not correct it.
  std::vector<int64_t> early;
  for (auto b : interior) early.push_back(b - 1);
  EXPECT_NEAR(beat_alignment_bailando(body, early, bailando), 1.0, 1e-12);
  EXPECT_NEAR(beat_alignment_bailando(body, interior, bailando), std::exp(-1.0 / 18.0), 1e-12);
  std::vector<int64_t> late;
  for (auto b : early) late.push_back(b + 3);
  EXPECT_NEAR(beat_alignment_bailando(body, late, bailando), std::exp(-9.0 / 18.0), 1e-12);
}

}  // namespace
}  // namespace troupe::eval
