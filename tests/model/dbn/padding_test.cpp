// Padding dancers (a padded cache, `troupe data prepare --pad-to`): whatever they hold, the real
// dancers' predictions, losses and gradients stay the same; a real dancer's prediction equals
// the one without the padding; an all-true mask is the unmasked path, bit for bit.
#include <gtest/gtest.h>

#include "common/error_of.h"
#include "common/padding.h"
#include "dbn_test_util.h"
#include "model/dbn/losses.h"

namespace troupe::dbn {
namespace {
using testing::expect_close;
using troupe::testing::mixed_mask;
using troupe::testing::real_only;
using troupe::testing::with_other_padding;
using testing::random_music;
using testing::random_trajectories;
using testing::tiny_model;

// The first `real` dancers of one sample: (1, real, ...).
torch::Tensor real_part(const torch::Tensor& x, int64_t sample, int64_t real) {
  return x.narrow(0, sample, 1).narrow(1, 0, real);
}

TEST(DbnPadding, RealDancersPredictionsIgnoreThePaddingAndEqualThoseWithoutIt) {
  auto model = tiny_model(3);
  const auto& c = model->config();
  torch::manual_seed(4);
  const auto present = mixed_mask();
  const auto trajectories = random_trajectories(2, 4, c.window);
  const auto music = random_music(2, c.window + c.step, c);
  const auto padded = model->forward(trajectories, music, present);
  const auto repadded = model->forward(with_other_padding(trajectories, present), music, present);
  EXPECT_TRUE(torch::equal(real_only(padded, present), real_only(repadded, present)));
  // The padding is as good as absent: the real dancers alone predict the same.
  for (const auto& [sample, real] : {std::pair<int64_t, int64_t>{0, 3}, {1, 2}}) {
    const auto alone = model->forward(real_part(trajectories, sample, real), music.narrow(0, sample, 1));
    expect_close(real_part(padded, sample, real), alone, 1e-5, "sample " + std::to_string(sample));
  }
  // Without the mask the padding does leak into the real dancers (the test can fail).
  const auto unmasked = model->forward(trajectories, music);
  const auto unmasked_repadded = model->forward(with_other_padding(trajectories, present), music);
  EXPECT_FALSE(torch::allclose(real_part(unmasked, 0, 3), real_part(unmasked_repadded, 0, 3)));
}

TEST(DbnPadding, AnAllTrueMaskIsTheUnmaskedPathExactly) {
  auto model = tiny_model(5);
  const auto& c = model->config();
  const auto trajectories = random_trajectories(2, 3, c.window + c.step);
  const auto music = random_music(2, c.window + c.step, c);
  const auto everyone = torch::ones({2, 3}, torch::kBool);
  const auto window = window_at(trajectories, music, 0, c), masked_window = window_at(trajectories, music, 0, c, everyone);
  EXPECT_TRUE(torch::equal(model->forward(window.trajectories, window.music),
                           model->forward(window.trajectories, window.music, everyone)));
  const auto plain = dbn_loss(model, window).terms(), masked = dbn_loss(model, masked_window).terms();
  for (size_t i = 0; i < plain.size(); ++i) EXPECT_EQ(plain[i].second, masked[i].second) << plain[i].first;
}

TEST(DbnPadding, TrainingLossAndGradientsIgnoreThePadding) {
  auto model = tiny_model(6);
  const auto& c = model->config();
  torch::manual_seed(7);
  const auto present = mixed_mask();
  const auto clips = random_trajectories(2, 4, c.window + c.step);
  const auto music = random_music(2, c.window + c.step, c);
  const auto loss_and_gradients = [&](const torch::Tensor& trajectories) {
    model->zero_grad();
    const DbnLoss loss = dbn_loss(model, window_at(trajectories, music, 0, c, present));
    loss.total.backward();
    std::vector<torch::Tensor> gradients;
    for (const auto& p : model->parameters()) {
      gradients.push_back(p.grad().defined() ? p.grad().clone() : torch::zeros_like(p));
    }
    return std::make_pair(loss.terms(), gradients);
  };
  const auto [terms, gradients] = loss_and_gradients(clips);
  const auto [other_terms, other_gradients] = loss_and_gradients(with_other_padding(clips, present));
  for (size_t i = 0; i < terms.size(); ++i) EXPECT_EQ(terms[i].second, other_terms[i].second) << terms[i].first;
  for (size_t i = 0; i < gradients.size(); ++i) {
    EXPECT_TRUE(torch::allclose(gradients[i], other_gradients[i], 0, 1e-7)) << "parameter " << i;
  }
}

TEST(DbnPadding, LossTermsAreThoseOfEachSamplesRealDancers) {
  torch::manual_seed(8);
  const auto present = mixed_mask();
  const auto prediction = torch::randn({2, 4, 6, 2}, torch::kFloat64);
  const auto target = torch::randn({2, 4, 6, 2}, torch::kFloat64);
  const auto real = [&](const torch::Tensor& x, int64_t sample) { return real_part(x, sample, sample == 0 ? 3 : 2); };
  const auto p0 = real(prediction, 0), p1 = real(prediction, 1), t0 = real(target, 0), t1 = real(target, 1);

  // Means over every real coordinate: sample 0 holds 3 of the 5 real dancers.
  const auto recon = (3 * reconstruction_loss(p0, t0) + 2 * reconstruction_loss(p1, t1)) / 5;
  expect_close(reconstruction_loss(prediction, target, present), recon, 1e-12, "recon");
  const auto velocity = (3 * velocity_loss(p0, t0) + 2 * velocity_loss(p1, t1)) / 5;
  expect_close(velocity_loss(prediction, target, present), velocity, 1e-12, "velocity");
  // Eq. 4 per sample with its own 1/(P-1), then the batch mean.
  const auto all_pairs = (distance_consistency_loss(p0, t0) + distance_consistency_loss(p1, t1)) / 2;
  expect_close(distance_consistency_loss(prediction, target, DistConPairs::kAll, present), all_pairs, 1e-12, "kAll");
  // Adjacent real pairs: 2 in sample 0, 1 in sample 1.
  const auto adjacent = (2 * distance_consistency_loss(p0, t0, DistConPairs::kAdjacent) +
                         distance_consistency_loss(p1, t1, DistConPairs::kAdjacent)) /
                        3;
  expect_close(distance_consistency_loss(prediction, target, DistConPairs::kAdjacent, present), adjacent, 1e-12,
               "kAdjacent");
  // One real dancer has no pairs.
  const auto alone = torch::tensor({true, false, false, false}).view({1, 4});
  EXPECT_EQ(distance_consistency_loss(prediction.narrow(0, 0, 1), target.narrow(0, 0, 1), DistConPairs::kAll, alone)
                .item<double>(),
            0.0);
}

TEST(DbnPadding, AMaskOfTheWrongShapeOrWithoutARealDancerIsAnError) {
  auto model = tiny_model();
  const auto& c = model->config();
  const auto trajectories = random_trajectories(2, 3, c.window);
  const auto music = random_music(2, c.window + c.step, c);
  const auto nobody = torch::tensor({true, true, true, false, false, false}).view({2, 3});
  EXPECT_NE(troupe::testing::error_of([&] { model->forward(trajectories, music, nobody); })
                .find("DBN input: every sample needs at least one real"),
            std::string::npos);
  EXPECT_NE(troupe::testing::error_of([&] { model->forward(trajectories, music, torch::ones({2, 4}, torch::kBool)); })
                .find("the dancer mask must be (batch 2, dancers 3)"),
            std::string::npos);
}

}  // namespace
}  // namespace troupe::dbn
