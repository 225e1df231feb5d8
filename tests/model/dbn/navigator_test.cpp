#include "model/dbn/navigator.h"

#include <cstdio>
#include <sstream>

#include "core/error.h"
#include "dbn_test_util.h"
#include "model/dbn/checkpoint.h"

namespace troupe::dbn {
namespace {
using testing::expect_close;
using testing::max_abs_difference;
using testing::random_music;
using testing::random_trajectories;
using testing::tiny_model;

TEST(DbnConfig, PaperPresetIsThePapersModel) {
  const auto c = DbnConfig::preset("paper");
  EXPECT_EQ(c.heads, 8);
  EXPECT_EQ(c.hidden, 64);
  EXPECT_EQ(c.blocks, 6);
  EXPECT_EQ(c.lstm_layers, 3);
  EXPECT_EQ(c.lambda_velocity, 2.0);
  EXPECT_EQ(c.lambda_distcon, 2.0);
  EXPECT_EQ(c.distcon_pairs, DistConPairs::kAll);
  for (const auto* name : {"tiny", "small", "paper"}) EXPECT_NO_THROW(DbnConfig::preset(name).validate()) << name;
  EXPECT_THROW(DbnConfig::preset("huge"), Error);
  auto bad = DbnConfig::tiny();
  bad.heads = 3;  // 16 is not a multiple of 3
  EXPECT_THROW(DanceBeatNavigator{bad}, Error);
  bad = DbnConfig::tiny();
  bad.step = bad.window + 1;
  EXPECT_THROW(bad.validate(), Error);
}

TEST(DanceBeatNavigator, OutputShapeForEveryDancerCountAndLength) {
  auto model = tiny_model();
  const auto& c = model->config();
  for (int64_t dancers = 1; dancers <= c.max_dancers; ++dancers) {
    for (int64_t frames : {int64_t{1}, int64_t{5}, c.window}) {
      const auto out = model->forward(random_trajectories(2, dancers, frames), random_music(2, frames + c.step, c));
      ASSERT_EQ(out.sizes(), (std::vector<int64_t>{2, dancers, frames, 2}))
          << dancers << " dancers, " << frames << " frames";
      EXPECT_TRUE(torch::isfinite(out).all().item<bool>());
    }
  }
}

TEST(DanceBeatNavigator, PaperModelRunsFiveDancers) {
  torch::manual_seed(0);
  DanceBeatNavigator model(DbnConfig::paper());
  model->eval();
  const auto& c = model->config();
  const auto out = model->forward(random_trajectories(1, 5, c.window), random_music(1, c.window + c.step, c));
  EXPECT_EQ(out.sizes(), (std::vector<int64_t>{1, 5, c.window, 2}));
}

int64_t parameter_count(const DanceBeatNavigator& model) {
  int64_t n = 0;
  for (const auto& p : model->parameters()) n += p.numel();
  return n;
}

// Counted by hand for hidden 64, 8 heads, W 100, 35-d music, 10 identities:
// music-MLP 35*256+256 + 256*256+256 + 256*64+64 = 91,456; LSTM 17,408 + 2 * 33,280 = 83,968;
// identity 640; each block 2 LN 256 + q,k,v,out 16,640 + B 8*100 + MLP 33,088 = 50,784, six of
// them 304,704; final LN 128; decoder 16,512 * 2 + 8,256 + 130 = 41,410.
TEST(DanceBeatNavigator, PaperModelHasTheHandCountedParameters) {
  EXPECT_EQ(parameter_count(DanceBeatNavigator(DbnConfig::paper())), 91456 + 83968 + 640 + 304704 + 128 + 41410);
}

// Output frame t may read trajectory frames <= t and music frames <= t + step, nothing later.
TEST(DanceBeatNavigator, OutputsAreCausalInTime) {
  auto model = tiny_model();
  const auto& c = model->config();
  const int64_t frames = c.window, cut = 9;  // outputs 0..cut must not see what follows
  const auto traj = random_trajectories(2, 3, frames);
  const auto music = random_music(2, frames + c.step, c);
  const auto out = model->forward(traj, music);

  auto later_traj = traj.clone(), later_music = music.clone();
  later_traj.narrow(2, cut + 1, frames - cut - 1).add_(torch::randn({2, 3, frames - cut - 1, 2}));
  later_music.narrow(1, cut + c.step + 1, frames - cut - 1).add_(torch::randn({2, frames - cut - 1, c.music_dim}));
  const auto perturbed = model->forward(later_traj, later_music);
  expect_close(perturbed.narrow(2, 0, cut + 1), out.narrow(2, 0, cut + 1), 1e-6, "outputs up to the cut");
  EXPECT_GT(
      max_abs_difference(perturbed.narrow(2, cut + 1, frames - cut - 1), out.narrow(2, cut + 1, frames - cut - 1)),
      1e-3)
      << "later outputs should see the perturbation";

  // The music of the predicted frame (t + step) is read; the trajectory at t is read.
  auto target_music = music.clone();
  target_music.narrow(1, cut + c.step, 1).add_(1.0);
  EXPECT_GT(max_abs_difference(model->forward(traj, target_music).select(2, cut), out.select(2, cut)), 1e-4);
  auto own_frame = traj.clone();
  own_frame.narrow(2, cut, 1).add_(0.5);
  EXPECT_GT(max_abs_difference(model->forward(own_frame, music).select(2, cut), out.select(2, cut)), 1e-4);
}

// The lag bias B starts at zero; tests that check its lookup give it random values.
void randomize_lag_bias(DanceBeatNavigator& model) {
  torch::NoGradGuard no_grad;
  for (auto& p : model->named_parameters())
    if (p.key().find("lag_bias") != std::string::npos) p.value().normal_(0.0, 2.0);
}

// The same frames give the same outputs whatever the call's length, with a non-zero bias B (it
// starts at zero): the attention's chunking by query frame, which depends on the length, and
// the bias lookup by lag must agree with the full computation.
TEST(DanceBeatNavigator, ATruncatedCallGivesTheSameOutputs) {
  auto model = tiny_model();
  const auto& c = model->config();
  randomize_lag_bias(model);
  const auto traj = random_trajectories(2, 3, c.window);
  const auto music = random_music(2, c.window + c.step, c);
  const auto full = model->forward(traj, music);
  for (int64_t frames : {1, 2, 5, 7, 11, 15}) {
    const auto part = model->forward(traj.narrow(2, 0, frames), music.narrow(1, 0, frames + c.step));
    expect_close(part, full.narrow(2, 0, frames), 1e-5, std::to_string(frames) + " frames");
  }
}

TEST(DanceBeatNavigator, DancersAttendToEachOther) {
  auto model = tiny_model();
  const auto& c = model->config();
  const auto traj = random_trajectories(1, 3, c.window);
  const auto music = random_music(1, c.window + c.step, c);
  auto moved = traj.clone();
  moved.select(1, 2).add_(0.5);
  EXPECT_GT(max_abs_difference(model->forward(moved, music).select(1, 0), model->forward(traj, music).select(1, 0)),
            1e-4)
      << "dancer 0 should react to dancer 2";
}

// Swapping two dancers' inputs swaps the outputs exactly when every dancer has the same
// identity code (nothing else in the model knows the order), and not with the learned codes.
TEST(DanceBeatNavigator, IdentityEncodingMakesOutputsDependOnDancerOrder) {
  auto model = tiny_model();
  const auto& c = model->config();
  const auto traj = random_trajectories(2, 4, c.window);
  const auto music = random_music(2, c.window + c.step, c);
  const auto order = torch::tensor({2, 1, 0, 3});
  const auto swapped_in = traj.index_select(1, order);

  const auto out = model->forward(traj, music);
  const auto out_swapped = model->forward(swapped_in, music);
  EXPECT_GT(max_abs_difference(out_swapped, out.index_select(1, order)), 1e-3)
      << "with identity encoding the slot a dancer occupies matters";

  torch::Tensor identity;
  for (auto& p : model->named_parameters())
    if (p.key().find("identity") != std::string::npos) identity = p.value();
  ASSERT_TRUE(identity.defined());
  {
    torch::NoGradGuard no_grad;
    identity.copy_(identity[0].clone().expand_as(identity));
  }
  expect_close(model->forward(swapped_in, music), model->forward(traj, music).index_select(1, order), 1e-5,
               "without identity codes the model is order-equivariant");
}

// Generation asks for the newest predictions only: those must be the full call's last frames,
// with padding dancers too.
TEST(DanceBeatNavigator, OnlyTheLastOutputsAreTheFullCallsLastFrames) {
  auto model = tiny_model();
  model->eval();  // no dropout, so both calls see the same weights
  const auto& c = model->config();
  randomize_lag_bias(model);
  const auto traj = random_trajectories(2, 3, c.window);
  const auto music = random_music(2, c.window + c.step, c);
  const auto present = torch::tensor({true, true, true, true, false, true}).view({2, 3});
  const auto full = model->forward(traj, music, present);
  for (int64_t outputs : {int64_t{1}, c.step, c.window}) {
    const auto last = model->forward(traj, music, present, outputs);
    ASSERT_EQ(last.sizes(), (std::vector<int64_t>{2, 3, outputs, 2}));
    expect_close(last, full.narrow(2, c.window - outputs, outputs), 1e-5, std::to_string(outputs) + " outputs");
  }
  EXPECT_THROW(model->forward(traj, music, present, c.window + 1), Error);
  EXPECT_THROW(model->forward(traj, music, present, -1), Error);
}

// Inference without gradients runs each attention block's per-token work in two chunked calls
// (forward_every_frame); with gradients it takes the training path. Both give the same outputs,
// on 2 threads so that the rows really split into chunks.
TEST(DanceBeatNavigator, InferenceWithoutGradientsEqualsTheTrainingPath) {
  const int threads = torch::get_num_threads();
  torch::set_num_threads(2);
  auto model = tiny_model();
  const auto& c = model->config();
  randomize_lag_bias(model);
  const auto traj = random_trajectories(2, 3, c.window);
  const auto music = random_music(2, c.window + c.step, c);
  const auto present = torch::tensor({true, true, true, true, false, true}).view({2, 3});
  const auto with_gradients = model->forward(traj, music, present).detach();
  torch::Tensor without;
  {
    torch::NoGradGuard no_grad;
    without = model->forward(traj, music, present);
  }
  torch::set_num_threads(threads);
  expect_close(without, with_gradients, 1e-5);
}

TEST(DanceBeatNavigator, RejectsInputsOfTheWrongShape) {
  auto model = tiny_model();
  const auto& c = model->config();
  const auto music = random_music(1, c.window + c.step, c);
  EXPECT_THROW(model->forward(random_trajectories(1, c.max_dancers + 1, c.window), music), Error);
  EXPECT_THROW(model->forward(random_trajectories(1, 2, c.window + 1), random_music(1, c.window + 1 + c.step, c)),
               Error);
  EXPECT_THROW(model->forward(random_trajectories(1, 2, c.window), music.narrow(1, 0, c.window)), Error);
  EXPECT_THROW(
      model->forward(random_trajectories(1, 2, c.window), torch::randn({1, c.window + c.step, c.music_dim + 1})),
      Error);
  EXPECT_THROW(model->forward(torch::rand({1, 2, c.window, 3}), music), Error);
}

std::string temp_path(const std::string& name) { return ::testing::TempDir() + "troupe_dbn_" + name; }

torch::serialize::InputArchive reread(torch::serialize::OutputArchive& archive) {
  std::stringstream bytes;
  archive.save_to(bytes);
  torch::serialize::InputArchive in;
  in.load_from(bytes);
  return in;
}

TEST(DbnCheckpoint, RoundTripRestoresConfigAndWeights) {
  auto config = DbnConfig::tiny();
  config.music_dim = 7;
  config.distcon_pairs = DistConPairs::kAdjacent;
  config.lambda_distcon = 0.5;
  torch::manual_seed(3);
  DanceBeatNavigator model(config);
  model->eval();
  const auto path = temp_path("roundtrip.pt");
  save_dbn(path, model);
  auto loaded = load_dbn(path);
  loaded->eval();
  EXPECT_EQ(loaded->config().music_dim, 7);
  EXPECT_EQ(loaded->config().distcon_pairs, DistConPairs::kAdjacent);
  EXPECT_EQ(loaded->config().lambda_distcon, 0.5);
  EXPECT_EQ(loaded->config().window, config.window);
  const auto traj = random_trajectories(2, 3, config.window);
  const auto music = random_music(2, config.window + config.step, config);
  EXPECT_TRUE(torch::equal(loaded->forward(traj, music), model->forward(traj, music)));
  std::remove(path.c_str());
}

TEST(DbnCheckpoint, BadFilesGiveErrorsNamingThePath) {
  const auto path = temp_path("corrupt.pt");
  {
    FILE* f = std::fopen(path.c_str(), "wb");
    std::fputs("not a checkpoint", f);
    std::fclose(f);
  }
  try {
    load_dbn(path);
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
  EXPECT_THROW(load_dbn(temp_path("missing.pt")), Error);

  // A valid tiny config over the weights of a narrower model.
  torch::serialize::OutputArchive tiny_archive;
  save_dbn(tiny_archive, DanceBeatNavigator(DbnConfig::tiny()));
  auto tiny_in = reread(tiny_archive);
  torch::serialize::OutputArchive mixed;
  for (const auto& key : tiny_in.keys()) {
    if (key.rfind("dbn.config.", 0) != 0) continue;
    torch::Tensor value;
    tiny_in.read(key, value);
    mixed.write(key, value);
  }
  auto narrow_config = DbnConfig::tiny();
  narrow_config.hidden = 8;
  torch::serialize::OutputArchive narrow_weights;
  DanceBeatNavigator(narrow_config)->save(narrow_weights);
  mixed.write("dbn.weights", narrow_weights);
  auto mixed_in = reread(mixed);
  EXPECT_THROW(load_dbn(mixed_in), Error);
}

}  // namespace
}  // namespace troupe::dbn
