#include "model/dbn/losses.h"

#include <chrono>
#include <cmath>

#include "core/error.h"
#include "dbn_test_util.h"

namespace troupe::dbn {
namespace {
using testing::expect_close;
constexpr double kPi = 3.14159265358979323846;

// Eq. 4 written out: (1/(C-1)) sum_{i<j} ||(p^i - p^j) - (p̂^i - p̂^j)||^2 per frame, averaged
// over the batch and the frames.
double distcon_brute_force(const torch::Tensor& pred, const torch::Tensor& truth) {
  const auto p = pred.accessor<double, 4>(), t = truth.accessor<double, 4>();
  const int64_t batch = pred.size(0), dancers = pred.size(1), frames = pred.size(2);
  double total = 0;
  for (int64_t b = 0; b < batch; ++b)
    for (int64_t w = 0; w < frames; ++w)
      for (int64_t i = 0; i < dancers; ++i)
        for (int64_t j = i + 1; j < dancers; ++j)
          for (int64_t k = 0; k < 2; ++k) {
            const double d = (t[b][i][w][k] - t[b][j][w][k]) - (p[b][i][w][k] - p[b][j][w][k]);
            total += d * d;
          }
  return total / (dancers - 1) / static_cast<double>(batch * frames);
}

// The official code's variant: MSE over the differences of neighbouring dancer indices.
double distcon_adjacent_brute_force(const torch::Tensor& pred, const torch::Tensor& truth) {
  const auto p = pred.accessor<double, 4>(), t = truth.accessor<double, 4>();
  const int64_t batch = pred.size(0), dancers = pred.size(1), frames = pred.size(2);
  double total = 0;
  for (int64_t b = 0; b < batch; ++b)
    for (int64_t d = 0; d + 1 < dancers; ++d)
      for (int64_t w = 0; w < frames; ++w)
        for (int64_t k = 0; k < 2; ++k) {
          const double diff = (p[b][d + 1][w][k] - p[b][d][w][k]) - (t[b][d + 1][w][k] - t[b][d][w][k]);
          total += diff * diff;
        }
  return total / static_cast<double>(batch * (dancers - 1) * frames * 2);
}

TEST(DistanceConsistency, AllPairsEqualsTheDoubleLoopOfEq4) {
  torch::manual_seed(0);
  for (int64_t dancers = 2; dancers <= 7; ++dancers) {
    const auto pred = torch::randn({3, dancers, 6, 2}, torch::kFloat64);
    const auto truth = torch::randn({3, dancers, 6, 2}, torch::kFloat64);
    EXPECT_NEAR(distance_consistency_loss(pred, truth).item<double>(), distcon_brute_force(pred, truth), 1e-10)
        << dancers;
    EXPECT_NEAR(distance_consistency_loss(pred, truth, DistConPairs::kAdjacent).item<double>(),
                distcon_adjacent_brute_force(pred, truth), 1e-10)
        << dancers;
  }
}

TEST(DistanceConsistency, ZeroWhenThePredictionIsTheTruthShiftedTogether) {
  torch::manual_seed(1);
  const auto truth = torch::randn({2, 5, 8, 2}, torch::kFloat64);
  const auto shift = torch::randn({2, 1, 8, 2}, torch::kFloat64) * 3;  // per frame, same for every dancer
  const auto pred = truth + shift;
  EXPECT_NEAR(distance_consistency_loss(pred, truth).item<double>(), 0.0, 1e-12);
  EXPECT_NEAR(distance_consistency_loss(pred, truth, DistConPairs::kAdjacent).item<double>(), 0.0, 1e-12);
  EXPECT_GT(reconstruction_loss(pred, truth).item<double>(), 0.1) << "the positions themselves are wrong";
}

TEST(DistanceConsistency, OneDancerOffByAVectorCostsItsSquaredLength) {
  // Moving one dancer by s breaks its C-1 pairs by ||s||^2 each; 1/(C-1) makes it ||s||^2.
  const auto truth = torch::zeros({1, 4, 3, 2}, torch::kFloat64);
  auto pred = truth.clone();
  pred.select(1, 2).select(-1, 0).fill_(0.3);
  pred.select(1, 2).select(-1, 1).fill_(-0.4);
  EXPECT_NEAR(distance_consistency_loss(pred, truth).item<double>(), 0.25, 1e-12);
  EXPECT_EQ(distance_consistency_loss(pred.narrow(1, 0, 1), truth.narrow(1, 0, 1)).item<double>(), 0.0) << "one dancer";
}

TEST(VelocityLoss, ComparesFrameToFrameDisplacements) {
  const auto t = torch::arange(10, torch::kFloat64).view({1, 1, 10, 1});
  const auto truth = torch::cat({torch::sin(t), torch::cos(t)}, -1).expand({2, 3, 10, 2}).contiguous();
  EXPECT_NEAR(velocity_loss(truth + 0.7, truth).item<double>(), 0.0, 1e-12) << "a constant offset keeps the velocity";
  // A drift of (0.1, -0.3) per frame: displacement errors 0.1 and -0.3, MSE (0.01 + 0.09) / 2.
  const auto drift = t * torch::tensor({0.1, -0.3}, torch::kFloat64);
  EXPECT_NEAR(velocity_loss(truth + drift, truth).item<double>(), 0.05, 1e-12);
}

TEST(DbnLoss, WeightsTheTermsAsThePaper) {
  torch::manual_seed(2);
  const auto pred = torch::randn({2, 3, 8, 2}), truth = torch::randn({2, 3, 8, 2});
  const auto loss = dbn_loss(pred, truth, DbnConfig::paper());
  EXPECT_NEAR(loss.total.item<double>(),
              loss.recon.item<double>() + 2 * loss.velocity.item<double>() + 2 * loss.distcon.item<double>(), 1e-5);
  EXPECT_NEAR(loss.recon.item<double>(), (pred - truth).pow(2).mean().item<double>(), 1e-6);
  const auto terms = loss.terms();
  ASSERT_EQ(terms.size(), 4u);
  EXPECT_EQ(terms[0].first, "loss");
  EXPECT_EQ(terms[3].first, "distcon");
  EXPECT_DOUBLE_EQ(terms[3].second, loss.distcon.item<double>());
}

TEST(WindowAt, TargetsAreTheInputsShiftedByStep) {
  const auto c = DbnConfig::tiny();
  const int64_t frames = c.window + c.step + 6;
  // Every coordinate holds its frame index, every music value too.
  const auto frame = torch::arange(frames, torch::kFloat32);
  const auto clip = frame.view({1, 1, frames, 1}).expand({2, 3, frames, 2});
  const auto music = frame.view({1, frames, 1}).expand({2, frames, c.music_dim});
  const auto w = window_at(clip, music, 5, c);
  EXPECT_EQ(w.trajectories.sizes(), (std::vector<int64_t>{2, 3, c.window, 2}));
  EXPECT_EQ(w.targets[0][0][0][0].item<float>(), 5 + c.step);
  EXPECT_EQ(w.trajectories[1][2][c.window - 1][1].item<float>(), 5 + c.window - 1);
  EXPECT_EQ(w.music.size(1), c.window + c.step);
  EXPECT_EQ(w.music[0][c.window + c.step - 1][0].item<float>(), 5 + c.window + c.step - 1);
  EXPECT_NO_THROW(window_at(clip, music, 6, c));
  EXPECT_THROW(window_at(clip, music, 7, c), Error);
  EXPECT_THROW(window_at(clip, music, -1, c), Error);
}

// A few dancers on smooth curves with one fixed piece of music: every training window of the
// clip in one batch. A working model, loss and optimizer must fit it.
TEST(DbnTraining, TinyConfigOverfitsOneClip) {
  torch::manual_seed(0);
  auto config = DbnConfig::tiny();
  const int64_t dancers = 3, frames = 48;
  const auto t = torch::arange(frames, torch::kFloat32) / frames;  // (T,)
  std::vector<torch::Tensor> paths;
  for (int64_t d = 0; d < dancers; ++d) {
    const double phase = 2.0 * d, offset = 0.5 * (d - 1);
    paths.push_back(
        torch::stack({0.3 * torch::cos(2 * kPi * t + phase) + offset, 0.3 * torch::sin(4 * kPi * t + phase)}, -1));
  }
  const auto clip = torch::stack(paths).unsqueeze(0);  // (1, C, T, 2)
  const auto music = torch::randn({1, frames, config.music_dim});
  std::vector<DbnWindow> windows;
  for (int64_t s = 0; s + config.window + config.step <= frames; ++s)
    windows.push_back(window_at(clip, music, s, config));
  std::vector<torch::Tensor> x, m, y;
  for (const auto& w : windows) x.push_back(w.trajectories), m.push_back(w.music), y.push_back(w.targets);
  const DbnWindow batch{torch::cat(x), torch::cat(m), torch::cat(y)};

  DanceBeatNavigator model(config);
  torch::optim::AdamW optimizer(model->parameters(), torch::optim::AdamWOptions(2e-3));
  const double initial = dbn_loss(model, batch).total.item<double>();
  double loss = initial;
  const auto start = std::chrono::steady_clock::now();
  for (int step = 0; step < 600 && loss > initial / 20; ++step) {
    optimizer.zero_grad();
    auto l = dbn_loss(model, batch);
    l.total.backward();
    optimizer.step();
    loss = l.total.item<double>();
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  model->eval();
  const double final_loss = dbn_loss(model, batch).total.item<double>();
  EXPECT_LE(final_loss, initial / 10) << "initial " << initial << ", final " << final_loss << " after " << seconds
                                      << " s";
  EXPECT_LT(seconds, 60.0);
}

}  // namespace
}  // namespace troupe::dbn
