// Floor limits on generated trajectories: analytic paths (too fast, a head-on
// crossing, coincident roots) and the DBN roll-out that feeds on corrected chunks.
#include "model/dbn/floor_limits.h"

#include "core/error.h"
#include "dbn_test_util.h"
#include "model/dbn/generate.h"

namespace troupe::dbn {
namespace {
using testing::random_music;
using testing::tiny_model;

constexpr double kFps = 30.0;

// (1, C, T, 2) straight lines: dancer c starts at starts[c] and moves by velocities[c] m/s.
torch::Tensor straight_paths(const std::vector<std::array<double, 2>>& starts,
                             const std::vector<std::array<double, 2>>& velocities, int64_t frames) {
  auto paths = torch::empty({1, static_cast<int64_t>(starts.size()), frames, 2}, torch::kFloat64);
  for (size_t c = 0; c < starts.size(); ++c) {
    for (int64_t t = 0; t < frames; ++t) {
      for (int k = 0; k < 2; ++k) paths[0][c][t][k] = starts[c][k] + velocities[c][k] * static_cast<double>(t) / kFps;
    }
  }
  return paths;
}

torch::Tensor speeds(const torch::Tensor& paths) {  // (B, C, T - 1) m/s
  const auto T = paths.size(2);
  return (paths.narrow(2, 1, T - 1) - paths.narrow(2, 0, T - 1)).norm(2, -1) * kFps;
}

torch::Tensor pair_distance(const torch::Tensor& paths, int64_t a, int64_t b) {  // (T,)
  return (paths[0][a] - paths[0][b]).norm(2, -1);
}

TEST(FloorLimits, PathsWithinTheLimitsAreKeptAsTheyAre) {
  const auto paths = straight_paths({{0, 0}, {2, 0}}, {{1.0, 0.5}, {-0.3, 1.2}}, 40);
  EXPECT_TRUE(torch::allclose(keep_within_limits(paths, 0, FloorLimits{}), paths, 0, 1e-12));
}

TEST(FloorLimits, TooFastARootGoesTheSameWayAtTheTopSpeed) {
  const auto paths = straight_paths({{0, 0}}, {{3.0, 4.0}}, 31);  // 5 m/s
  const auto out = keep_within_limits(paths, 0, FloorLimits{});
  EXPECT_NEAR(speeds(out).max().item<double>(), 2.5, 1e-9);
  EXPECT_NEAR(speeds(out).min().item<double>(), 2.5, 1e-9);
  // One second at 2.5 m/s along (0.6, 0.8).
  EXPECT_NEAR(out[0][0][30][0].item<double>(), 1.5, 1e-9);
  EXPECT_NEAR(out[0][0][30][1].item<double>(), 2.0, 1e-9);
}

TEST(FloorLimits, DancersWalkingThroughEachOtherPassAtTheMinimumDistance) {
  // Head-on along x, 1 m/s each, crossing at x = 1 at frame 30.
  const auto paths = straight_paths({{0, 0}, {2, 0}}, {{1, 0}, {-1, 0}}, 61);
  EXPECT_LT(pair_distance(paths, 0, 1).min().item<double>(), 0.01);
  const auto out = keep_within_limits(paths, 0, FloorLimits{});
  const auto apart = pair_distance(out, 0, 1);
  EXPECT_GE(apart.min().item<double>(), 0.5);
  EXPECT_NEAR(apart.min().item<double>(), 0.5, 1e-6) << "pushed no further than needed";
  // The push is symmetric: the pair's midpoint stays on the requested one.
  const auto middle = (out[0][0] + out[0][1]) / 2, requested = (paths[0][0] + paths[0][1]) / 2;
  EXPECT_LT((middle - requested).abs().max().item<double>(), 1e-9);
  EXPECT_TRUE(torch::equal(out.narrow(2, 0, 5), paths.narrow(2, 0, 5))) << "far apart, untouched";
}

TEST(FloorLimits, CoincidentRootsAndCrowdsAreSpreadOut) {
  auto crowd = torch::zeros({1, 4, 1, 2}, torch::kFloat64);  // four dancers on one spot
  const auto out = keep_within_limits(crowd, 0, FloorLimits{});
  for (int64_t a = 0; a < 4; ++a) {
    for (int64_t b = a + 1; b < 4; ++b) EXPECT_GE(pair_distance(out, a, b).item<double>(), 0.5) << a << b;
  }
}

TEST(FloorLimits, FixedFramesAreKeptAndBadShapesRefused) {
  const auto paths = straight_paths({{0, 0}, {0.1, 0}}, {{9, 0}, {9, 0}}, 10);  // too close and too fast
  const auto out = keep_within_limits(paths, 3, FloorLimits{});
  EXPECT_TRUE(torch::equal(out.narrow(2, 0, 3), paths.narrow(2, 0, 3)));
  EXPECT_GE(pair_distance(out, 0, 1).narrow(0, 3, 7).min().item<double>(), 0.5 - 1e-9);
  EXPECT_THROW(keep_within_limits(torch::zeros({2, 3, 2}), 0, FloorLimits{}), Error);
  EXPECT_THROW(keep_within_limits(paths, 11, FloorLimits{}), Error);
}

// One root walks out of the area and is held at its edge; a pair pressed against the edge
// still ends min_distance apart, along the edge-free side, inside the area.
TEST(FloorLimits, RootsStayInTheAreaAndPairsAgainstItsEdgeKeepTheirDistance) {
  FloorLimits limits;
  limits.min_distance = 1.0;
  limits.area = {-2.0, 2.0, -1.0, 1.0};
  const auto leaving = keep_within_limits(straight_paths({{0.0, 0.0}}, {{2.0, 0.0}}, 60), 0, limits);
  EXPECT_NEAR(leaving[0][0][59][0].item<double>(), 2.0, 1e-12);  // it would be at 3.93 m
  EXPECT_NEAR(leaving[0][0][30][0].item<double>(), 2.0, 1e-12);
  EXPECT_NEAR(leaving[0][0][15][0].item<double>(), 1.0, 1e-12);  // on its way, untouched

  const auto pressed = keep_within_limits(straight_paths({{1.5, 0.5}, {1.9, 0.5}}, {{0.0, 0.0}, {0.0, 0.0}}, 2), 0, limits);
  EXPECT_GE(pair_distance(pressed, 0, 1).min().item<double>(), 1.0 - 1e-9);
  EXPECT_LE(pressed.select(-1, 0).max().item<double>(), 2.0);
  EXPECT_NEAR(pressed[0][1][1][0].item<double>(), 2.0, 1e-12);
}

TEST(RollOutCorrection, EveryChunkIsCorrectedBeforeItIsFedBack) {
  auto model = tiny_model();
  const auto& c = model->config();
  const auto formation = torch::rand({1, 3, 2}) * 2 - 1;
  // A correction that holds every dancer on its last known spot: the whole roll-out stands still.
  const ChunkCorrection stand_still = [](const torch::Tensor& before, const torch::Tensor& chunk) {
    return before.narrow(2, before.size(2) - 1, 1).expand_as(chunk).clone();
  };
  const auto out = roll_out(model, formation, random_music(1, 3 * c.window, c), 3 * c.window, stand_still);
  EXPECT_TRUE(torch::allclose(out, formation.unsqueeze(2).expand_as(out)));
}

TEST(GenerateTrajectories, WithLimitsTheMetresKeepToThem) {
  auto model = tiny_model();
  const auto& c = model->config();
  const auto xy = motion::Normalizer::fit(torch::tensor({{-4.0, -4.0}, {4.0, 4.0}}));  // normalized 1 = 4 m
  const auto formation = torch::tensor({{{-0.3, 0.0}, {0.0, 0.0}, {0.3, 0.0}}});    // 1.2 m apart
  const auto music = random_music(1, 4 * c.window, c);
  FloorLimits limits;
  limits.max_speed = 1.0;
  limits.min_distance = 1.0;
  const auto metres = generate_trajectories(model, formation, music, 4 * c.window, &xy, &limits);
  const double float32_slack = 1e-4;  // the model's dtype: metres near 4 m carry ~5e-7 m of rounding
  EXPECT_LE(speeds(metres).max().item<double>(), 1.0 + float32_slack);
  for (int64_t a = 0; a < 3; ++a) {
    for (int64_t b = a + 1; b < 3; ++b) {
      EXPECT_GE(pair_distance(metres, a, b).min().item<double>(), 1.0 - float32_slack);
    }
  }
  EXPECT_THROW(generate_trajectories(model, formation, music, 20, nullptr, &limits), Error) << "limits need metres";
}

// Beyond the normalizer's range un-normalizing clips, and roots clipped onto one edge would
// collapse together: with limits, the roots keep inside the range and apart.
TEST(GenerateTrajectories, WithLimitsTheRootsKeepInsideTheTrainingRangeAndApart) {
  auto model = tiny_model();
  const auto& c = model->config();
  const auto xy = motion::Normalizer::fit(torch::tensor({{-1.0, -0.5}, {1.0, 0.5}}));  // a 2 x 1 m range
  const auto formation = torch::tensor({{{-0.6, 0.0}, {0.0, 0.0}, {0.6, 0.0}}});
  FloorLimits limits;
  limits.min_distance = 0.6;
  const auto metres = generate_trajectories(model, formation, random_music(1, 6 * c.window, c), 6 * c.window, &xy, &limits);
  const double float32_slack = 1e-5;
  EXPECT_LE(metres.select(-1, 0).abs().max().item<double>(), 1.0 + float32_slack);
  EXPECT_LE(metres.select(-1, 1).abs().max().item<double>(), 0.5 + float32_slack);
  for (int64_t a = 0; a < 3; ++a) {
    for (int64_t b = a + 1; b < 3; ++b) {
      EXPECT_GE(pair_distance(metres, a, b).min().item<double>(), 0.6 - float32_slack);
    }
  }
}

}  // namespace
}  // namespace troupe::dbn
