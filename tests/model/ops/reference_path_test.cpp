// The whole networks on their CPU kernels against the same networks forced onto the plain
// libtorch references (model/common/ops.h): what a device without the kernels computes.
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "diffusion/trajectory_diffusion.h"
#include "model/common/ops.h"
#include "model/dbn/generate.h"
#include "model/dbn/losses.h"

namespace troupe {
namespace {

// fn() twice from the same generator state, on the kernels and on the references.
std::pair<torch::Tensor, torch::Tensor> both_ways(const std::function<torch::Tensor()>& fn) {
  torch::manual_seed(21);
  const auto kernels = fn();
  torch::manual_seed(21);
  const ops::ReferenceOnly reference;
  return {kernels, fn()};
}

double relative_difference(const torch::Tensor& a, const torch::Tensor& b) {
  return ((a.to(torch::kDouble) - b.to(torch::kDouble)).norm() / b.to(torch::kDouble).norm()).item<double>();
}

// Relative 1e-4, or 1e-7 absolute for gradients that are zero analytically (attention key
// biases: a softmax ignores what it adds to all of a query's scores).
void expect_same_gradient(const torch::Tensor& kernels, const torch::Tensor& reference, const std::string& name) {
  const double difference = (kernels - reference).norm().item<double>();
  EXPECT_LE(difference, 1e-4 * reference.norm().item<double>() + 1e-7) << name;
}

// A training pass both ways: pass() returns (output, loss); the outputs and every parameter's
// gradient of the loss must agree.
void expect_training_matches(torch::nn::Module& model,
                             const std::function<std::pair<torch::Tensor, torch::Tensor>()>& pass) {
  std::vector<torch::Tensor> gradients[2];
  int run = 0;
  const auto [kernels, reference] = both_ways([&] {
    model.zero_grad();
    const auto [output, loss] = pass();
    loss.backward();
    for (const auto& p : model.parameters()) gradients[run].push_back(p.grad().clone());
    ++run;
    return output.detach();
  });
  EXPECT_LT(relative_difference(kernels, reference), 1e-5);
  const auto names = model.named_parameters();
  for (size_t i = 0; i < gradients[0].size(); ++i) expect_same_gradient(gradients[0][i], gradients[1][i], names[i].key());
}

// A count-agnostic denoiser with dropout, padded to 4 dancers of which 3 are real.
struct DenoiserCase {
  tcdiff::TcdiffConfig config;
  torch::Tensor x_t, music, t, keep, present;
  DenoiserCase() {
    config = tcdiff::tcdiff_preset("tiny");
    config.fusion = tcdiff::FusionMode::kCountAgnostic;
    config.window = 24;
    torch::manual_seed(5);
    x_t = torch::randn({2, 4, 24, config.frame_dim});
    music = torch::randn({2, 24, config.music_dim});
    t = torch::tensor({3, 700}, torch::kLong);
    keep = torch::tensor({true, false});
    present = torch::tensor({{true, true, true, false}, {true, true, true, false}});
  }
};

TEST(ReferencePath, DenoiserTrainingForwardAndGradientsMatch) {
  const DenoiserCase c;
  torch::manual_seed(1);
  tcdiff::Denoiser model(c.config);
  model->train();  // dropout on: the masks must agree too
  // The output, and a weighted sum of it for the gradients.
  expect_training_matches(*model, [&] {
    const auto out = model(c.x_t, c.music, c.t, c.keep, c.present);
    return std::make_pair(out, (out * torch::linspace(-1, 1, out.size(-1))).sum());
  });
}

TEST(ReferencePath, GuidedSamplingMatchesInFp32AndBf16) {
  const DenoiserCase c;
  torch::manual_seed(1);
  tcdiff::Denoiser model(c.config);
  model->eval();
  const auto normalizer = motion::Normalizer::fit(torch::randn({64, c.config.frame_dim}));
  const auto trajectory = c.x_t.narrow(-1, 4, 2);
  for (const auto precision : {diffusion::Precision::kFp32, diffusion::Precision::kBf16}) {
    diffusion::TrajectoryDiffusion diffusion(model, normalizer, precision);
    const auto [kernels, reference] = both_ways(
        [&] { return diffusion.sample(c.music, trajectory, diffusion::DdimOptions{6, 1.0}, 2.0, {}, c.present); });
    // Real dancers only: padding dancers' samples mean nothing.
    const double difference = relative_difference(kernels.narrow(1, 0, 3), reference.narrow(1, 0, 3));
    EXPECT_LT(difference, precision == diffusion::Precision::kFp32 ? 1e-5 : 2e-2) << "bf16: " << (precision == diffusion::Precision::kBf16);
  }
}

TEST(ReferencePath, DbnTrainingForwardAndRollOutMatch) {
  auto config = dbn::DbnConfig::tiny();
  config.dropout = 0.1;
  torch::manual_seed(2);
  dbn::DanceBeatNavigator model(config);
  const auto paths = torch::rand({3, 3, 40, 2}) * 2 - 1;
  const auto music = torch::randn({3, 40, config.music_dim});
  const auto present = torch::tensor({{true, true, true}, {true, true, false}, {true, true, true}});
  const auto window = dbn::window_at(paths, music, 5, config, present);

  model->train();
  expect_training_matches(*model, [&] {
    const auto loss = dbn::dbn_loss(model, window).total;
    return std::make_pair(loss, loss);
  });

  model->eval();
  torch::NoGradGuard no_grad;
  const auto [rolled, rolled_reference] = both_ways(
      [&] { return dbn::generate_trajectories(model, paths.narrow(2, 0, config.window), music, 40); });
  EXPECT_LT(relative_difference(rolled, rolled_reference), 1e-5);
}

// The switch is scoped and per thread.
TEST(ReferencePath, TheSwitchEndsWithItsScope) {
  EXPECT_FALSE(ops::reference_only());
  {
    const ops::ReferenceOnly outer;
    {
      const ops::ReferenceOnly inner;
    }
    EXPECT_TRUE(ops::reference_only());
    const auto x = torch::ones({4, 8});
    EXPECT_FALSE(ops::linear_on_onednn(x, torch::ones({8, 8}), torch::ones({8})));
  }
  EXPECT_FALSE(ops::reference_only());
}

}  // namespace
}  // namespace troupe
