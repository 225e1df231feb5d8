// Network files as .npz (a model folder's dbn.npz and denoiser.npz): both networks and their
// training data come back exactly, and a tampered file is one error naming the file and what is
// wrong, before any network of a crafted size is built.
#include "model/common/npz_archive.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <unistd.h>

#include "common/error_of.h"
#include "model/common/training_data.h"
#include "model/dbn/checkpoint.h"
#include "model/tcdiff/checkpoint.h"

namespace troupe::model {
namespace {

namespace fs = std::filesystem;
using testing::error_of;

const CheckpointFormat kFormat{"troupe-test-network", 3};

std::string temp_path(const std::string& name) {
  return (fs::temp_directory_path() / ("troupe_npz_archive_" + std::to_string(::getpid()) + "_" + name)).string();
}

void expect_same_state(const torch::nn::Module& a, const torch::nn::Module& b) {
  const auto pa = a.named_parameters(), pb = b.named_parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (const auto& p : pa) EXPECT_TRUE(torch::equal(p.value(), pb[p.key()])) << p.key();
  const auto ba = a.named_buffers(), bb = b.named_buffers();
  ASSERT_EQ(ba.size(), bb.size());
  for (const auto& x : ba) EXPECT_TRUE(torch::equal(x.value(), bb[x.key()])) << x.key();
}

TrainingData some_training_data() {
  TrainingData data;
  const auto scale = torch::rand({151}, torch::kFloat64) + 0.5;
  data.normalizer = motion::Normalizer::from_stored(scale, torch::randn({151}, torch::kFloat64));
  data.window = 120;
  data.pad_to = 6;
  data.fingerprint = "cache-fingerprint";
  return data;
}

dbn::DanceBeatNavigator load_dbn_file(const std::string& path) {
  return load_npz_archive(path, kFormat, [](NpzArchiveReader& a) { return dbn::load_dbn(a); });
}

TEST(NpzArchive, BothNetworksAndTheirTrainingDataRoundTripExactly) {
  torch::manual_seed(3);
  const dbn::DanceBeatNavigator navigator(dbn::DbnConfig::tiny());
  auto config = tcdiff::tcdiff_preset("tiny");
  config.fusion = tcdiff::FusionMode::kCountAgnostic;  // the footwork adaptor's integer buffer is kept
  const tcdiff::Denoiser denoiser(config);
  const TrainingData data = some_training_data();
  const auto path = temp_path("both.npz");
  save_npz_archive(path, kFormat, [&](NpzArchiveWriter& a) {
    dbn::save_dbn(a, navigator);
    tcdiff::save_denoiser(a, denoiser);
    data.save(a);
    write_int(a, "run.step", 1234);
  });
  load_npz_archive(path, kFormat, [&](NpzArchiveReader& a) {
    auto dbn_back = dbn::load_dbn(a);
    auto denoiser_back = tcdiff::load_denoiser(a);
    EXPECT_EQ(config_difference(config_values(dbn_back->config()), config_values(navigator->config())), "");
    EXPECT_EQ(config_difference(config_values(denoiser_back->config()), config_values(denoiser->config())), "");
    expect_same_state(*dbn_back, *navigator);
    expect_same_state(*denoiser_back, *denoiser);
    const TrainingData data_back = TrainingData::load(a);
    EXPECT_TRUE(torch::equal(data_back.normalizer.scale(), data.normalizer.scale()));
    EXPECT_TRUE(torch::equal(data_back.normalizer.offset(), data.normalizer.offset()));
    EXPECT_EQ(data_back.window, 120);
    EXPECT_EQ(data_back.pad_to, 6);
    EXPECT_EQ(data_back.fingerprint, "cache-fingerprint");
    EXPECT_EQ(read_int(a, "run.step"), 1234);
    return 0;
  });
  fs::remove(path);
}

// A valid DBN file's members, changed by `tamper`, written to `name`.
std::string tampered_dbn_file(const std::string& name, const std::function<void(Npz&)>& tamper) {
  const auto valid = temp_path("valid_dbn.npz");
  save_npz_archive(valid, kFormat, [](NpzArchiveWriter& a) { dbn::save_dbn(a, dbn::DanceBeatNavigator(dbn::DbnConfig::tiny())); });
  Npz members = read_npz(valid);
  fs::remove(valid);
  tamper(members);
  NpzWriter out;
  for (const auto& [key, array] : members.arrays) out.add(key, array);
  for (const auto& [key, text] : members.strings) out.add_string(key, text);
  const auto path = temp_path(name);
  out.write(path);
  return path;
}

NpyArray scalar(double value, const std::string& dtype) {
  NpyArray a;
  a.dtype = dtype;
  a.data = {value};
  return a;
}

TEST(NpzArchive, ATamperedFileIsOneErrorNamingTheFileAndTheMember) {
  const std::string weight = "dbn.weights.music_encoder.mlp.0.weight";
  const std::vector<std::pair<std::function<void(Npz&)>, std::string>> cases = {
      {[&](Npz& z) { z.arrays.erase(weight); }, "weight 'music_encoder.mlp.0.weight' is missing"},
      {[&](Npz& z) { z.arrays.at(weight).shape.insert(z.arrays.at(weight).shape.begin(), 1); },
       "weight 'music_encoder.mlp.0.weight' is \"<f4\" (1, "},
      {[&](Npz& z) { z.arrays.at(weight).dtype = "<f8"; }, "weight 'music_encoder.mlp.0.weight' is \"<f8\""},
      {[](Npz& z) { z.arrays["dbn.weights.backdoor"] = scalar(1, "<f4"); }, "\"dbn.weights.backdoor\" is no weight"},
      {[](Npz& z) { z.arrays.at("dbn.config.hidden") = scalar(1 << 20, "<i8"); },
       "DBN checkpoint: its config needs at least"},
      {[](Npz& z) {
         z.arrays.erase("dbn.config.hidden");
         z.strings["dbn.config.hidden"] = "32";
       },
       "'dbn.config.hidden' is a string"},
      {[](Npz& z) { z.arrays.at("dbn.config.hidden") = scalar(5, "<u2"); }, "has dtype \"<u2\""},
      {[](Npz& z) { z.strings.at("troupe.format") = "troupe-dbn"; }, "is a \"troupe-dbn\" checkpoint"},
      {[](Npz& z) { z.arrays.at("troupe.format_version") = scalar(3, "<f8"); }, "'troupe.format_version' is not an integer"},
      {[](Npz& z) { z.strings.erase("troupe.format"); }, "not a Troupe checkpoint (no format stamp)"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const auto path = tampered_dbn_file("tampered" + std::to_string(i) + ".npz", cases[i].first);
    const std::string message = error_of([&] { load_dbn_file(path); });
    EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
    EXPECT_NE(message.find(cases[i].second), std::string::npos) << cases[i].second << " | " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    fs::remove(path);
  }
}

TEST(NpzArchive, ATruncatedFileIsRefusedNamingIt) {
  const auto path = tampered_dbn_file("truncated.npz", [](Npz&) {});
  const auto size = fs::file_size(path);
  fs::resize_file(path, size / 2);
  const std::string message = error_of([&] { load_dbn_file(path); });
  EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
  fs::remove(path);
}

}  // namespace
}  // namespace troupe::model
