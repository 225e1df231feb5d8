// Checkpoint plumbing: format stamps and versions, config round trips (both networks), checked
// weight loading and errors that name the file.
#include "common/error_of.h"
#include "model/common/checkpoint.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <unistd.h>

#include "model/dbn/checkpoint.h"
#include "model/tcdiff/checkpoint.h"

namespace troupe::model {
namespace {

namespace fs = std::filesystem;

std::string temp_path(const std::string& name) {
  return (fs::temp_directory_path() / ("troupe_train_ckpt_" + std::to_string(::getpid()) + "_" + name)).string();
}

using testing::error_of;

void expect_same_weights(const torch::nn::Module& a, const torch::nn::Module& b) {
  const auto pa = a.named_parameters(), pb = b.named_parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (const auto& p : pa) EXPECT_TRUE(torch::equal(p.value(), pb[p.key()])) << p.key();
}

tcdiff::TcdiffConfig tiny_count_agnostic() {
  auto config = tcdiff::tcdiff_preset("tiny");
  config.fusion = tcdiff::FusionMode::kCountAgnostic;
  config.use_footwork_adaptor = false;
  config.music_drop_prob = 0.35;
  return config;
}

TEST(CheckpointFormat, NewerAndOlderVersionsAndOtherFormatsAreRefusedNamingTheFile) {
  const auto path = temp_path("versions.pt");
  const auto save_with = [&](const model::CheckpointFormat& format) {
    model::save_checkpoint(path, format, [](auto& archive) { dbn::save_dbn(archive, dbn::DanceBeatNavigator(dbn::DbnConfig::tiny())); });
  };
  save_with({"troupe-dbn", dbn::kDbnCheckpointVersion + 1});
  auto message = error_of([&] { dbn::load_dbn(path); });
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("made by a newer Troupe"), std::string::npos) << message;

  save_with({"troupe-dbn", dbn::kDbnCheckpointVersion - 1});
  message = error_of([&] { dbn::load_dbn(path); });
  EXPECT_NE(message.find("made by an older Troupe"), std::string::npos) << message;

  save_with({"troupe-denoiser", 1});
  message = error_of([&] { dbn::load_dbn(path); });
  EXPECT_NE(message.find("is a \"troupe-denoiser\" checkpoint"), std::string::npos) << message;
  fs::remove(path);
}

TEST(CheckpointFormat, TruncatedAndMissingFilesAreNotReadableCheckpoints) {
  const auto path = temp_path("truncated.pt");
  tcdiff::save_denoiser(path, tcdiff::Denoiser(tiny_count_agnostic()));
  const auto size = fs::file_size(path);
  fs::resize_file(path, size / 2);
  auto message = error_of([&] { tcdiff::load_denoiser(path); });
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("not a readable checkpoint"), std::string::npos) << message;
  fs::remove(path);
  message = error_of([&] { tcdiff::load_denoiser(path); });
  EXPECT_NE(message.find("not a readable checkpoint"), std::string::npos) << message;
}

// The fuzzer's finds (fuzz/regressions/checkpoint): model files whose stored TorchScript code is
// corrupt. One made libtorch's reader throw an exception of its own; one (three flipped bits)
// crashed its type parser with SIGSEGV; one, with valid checksums, makes libtorch leak a block
// as it refuses it. All must end as our one-line error.
TEST(CheckpointFormat, ACorruptArchiveFailsAsAnErrorNamingTheFile) {
  for (const char* name : {"torchscript_code_corrupt_dbn.pt", "flipped_bits_crash_torchscript_parser_dbn.pt",
                           "libtorch_leak_on_valid_crc_archive.pt"}) {
    const std::string path = std::string(TROUPE_TEST_DATA) + "/../../fuzz/regressions/checkpoint/" + name;
    ASSERT_TRUE(fs::exists(path)) << path;
    const auto message = error_of([&] { dbn::load_dbn(path); });
    EXPECT_NE(message.find(path + ": not a readable checkpoint"), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

TEST(DenoiserCheckpoint, RoundTripRestoresConfigFusionModeAndWeights) {
  const auto config = tiny_count_agnostic();
  torch::manual_seed(5);
  tcdiff::Denoiser model(config);
  const auto path = temp_path("denoiser.pt");
  tcdiff::save_denoiser(path, model);
  const auto loaded = tcdiff::load_denoiser(path);
  EXPECT_EQ(model::config_difference(model::config_values(loaded->config()), model::config_values(config)), "");
  EXPECT_EQ(loaded->config().fusion, tcdiff::FusionMode::kCountAgnostic);
  EXPECT_FALSE(loaded->config().use_footwork_adaptor);
  expect_same_weights(*loaded, *model);
  fs::remove(path);
}

// Parameters and buffers: what write_weights stores.
int64_t parameter_count(const torch::nn::Module& module) {
  int64_t values = 0;
  for (const auto& p : module.parameters()) values += p.numel();
  for (const auto& b : module.buffers()) values += b.numel();
  return values;
}

// A stored config and the weights of another config as one archive.
std::string error_loading(const tcdiff::TcdiffConfig& stored, const tcdiff::TcdiffConfig& weights_of) {
  torch::serialize::OutputArchive out;
  model::write_config(out, "denoiser.config.", stored);
  model::write_weights(out, "denoiser.weights", *tcdiff::Denoiser(weights_of));
  std::stringstream bytes;
  out.save_to(bytes);
  torch::serialize::InputArchive in;
  in.load_from(bytes);
  return error_of([&] { tcdiff::load_denoiser(in); });
}

TEST(DenoiserCheckpoint, WeightsOfAnotherShapeAreRefused) {
  const auto stored = tiny_count_agnostic();
  auto wider = stored;  // more weights than the config needs, in other shapes
  wider.ff_dim *= 2;
  const auto message = error_loading(stored, wider);
  EXPECT_NE(message.find("weights do not match"), std::string::npos) << message;
}

// A crafted config is refused before its network is built: with a width of 2^20 building it
// would allocate terabytes.
TEST(DenoiserCheckpoint, AConfigNeedingMoreWeightsThanTheFileHoldsIsRefusedBeforeBuilding) {
  const auto weights_of = tiny_count_agnostic();
  auto crafted = weights_of;
  crafted.latent_dim = int64_t{1} << 20;
  const auto message = error_loading(crafted, weights_of);
  EXPECT_NE(message.find("denoiser checkpoint: its config needs at least"), std::string::npos) << message;
  EXPECT_NE(message.find("weights, the file holds " + std::to_string(parameter_count(*tcdiff::Denoiser(weights_of)))),
            std::string::npos)
      << message;
}

// A negative size would cancel the others out of the bound: music_encoder_layers at -4.8e18 let
// a file of a megabyte build a 2.8 GB fusion layer (found by fuzz_model_file).
TEST(DenoiserCheckpoint, ANegativeSizeIsRefusedBeforeBuilding) {
  const auto weights_of = tiny_count_agnostic();
  auto crafted = weights_of;
  crafted.music_encoder_layers = -4761149560738054911;
  crafted.fusion_hidden = int64_t{1} << 26;
  const auto message = error_loading(crafted, weights_of);
  EXPECT_NE(message.find("music_encoder_layers must be >= 0"), std::string::npos) << message;
}

// The bound the check uses is a lower bound: every preset, fusion mode and ablation builds at
// least as many weights (so no real file is refused), and the bound is close (within 5 %).
TEST(MinWeightCount, BoundsEveryPresetFromBelow) {
  for (const std::string preset : {"tiny", "small", "paper"}) {
    for (const auto fusion : {tcdiff::FusionMode::kPaper, tcdiff::FusionMode::kCountAgnostic}) {
      for (const bool ablate : {false, true}) {
        auto c = tcdiff::tcdiff_preset(preset);
        c.fusion = fusion;
        c.use_footwork_adaptor = c.use_fusion_projection = !ablate;
        const double built = static_cast<double>(parameter_count(*tcdiff::Denoiser(c)));
        EXPECT_LE(tcdiff::min_weight_count(c), built) << preset;
        if (preset != "tiny") {
          EXPECT_GE(tcdiff::min_weight_count(c), 0.95 * built) << preset;
        }
      }
    }
    const auto d = dbn::DbnConfig::preset(preset);
    const double built = static_cast<double>(parameter_count(*dbn::DanceBeatNavigator(d)));
    EXPECT_LE(d.min_weight_count(), built) << preset;
    if (preset != "tiny") {
      EXPECT_GE(d.min_weight_count(), 0.9 * built) << preset;
    }
  }
}

// A crafted file's layer count costs the bound no time: counting the Footwork Adaptor's layers
// one by one took 20 s on 4.3 billion of them (found by fuzz_model_file).
TEST(MinWeightCount, AHugeLayerCountIsBoundedAtOnce) {
  auto c = tcdiff::tcdiff_preset("small");
  c.csl_layers = int64_t{1} << 60;
  EXPECT_GT(tcdiff::min_weight_count(c), 1e18);
}

// A field added after a file was saved is one line in the config's field list: the older file
// lacks its key and loads with the field's default.
TEST(ConfigRead, AFieldAnOlderFileLacksTakesItsDefault) {
  auto saved = dbn::DbnConfig::tiny();
  saved.savgol_order = 1;
  torch::serialize::OutputArchive out;
  visit_config_fields(saved, [&](const char* name, const auto& field) {
    using Field = std::decay_t<decltype(field)>;
    if constexpr (!std::is_enum_v<Field>) {  // distcon_pairs and savgol_order play the newer fields
      if (std::string(name) != "savgol_order") out.write(std::string("dbn.config.") + name, torch::tensor(field));
    }
  });
  std::stringstream bytes;
  out.save_to(bytes);
  torch::serialize::InputArchive in;
  in.load_from(bytes);
  const auto loaded = read_config<dbn::DbnConfig>(in, "dbn.config.");
  EXPECT_EQ(loaded.savgol_order, dbn::DbnConfig{}.savgol_order);
  EXPECT_EQ(loaded.distcon_pairs, dbn::DbnConfig{}.distcon_pairs);
  EXPECT_EQ(loaded.hidden, saved.hidden);  // the fields it has are read
  EXPECT_EQ(loaded.window, saved.window);
}

TEST(ConfigValues, NameTheFirstDifferingField) {
  auto a = dbn::DbnConfig::tiny(), b = a;
  EXPECT_EQ(config_difference(config_values(a), config_values(b)), "");
  b.hidden = 32;
  EXPECT_EQ(config_difference(config_values(a), config_values(b)), "hidden: 16 vs 32");
}

// config.json and model.json keep each field's type: integers stay integers, enums are their
// integer value, flags booleans, rates numbers.
TEST(ConfigJson, WritesEachFieldAsItsOwnType) {
  auto config = tcdiff::tcdiff_preset("small");
  config.fusion = tcdiff::FusionMode::kCountAgnostic;
  const auto j = config_json(config);
  EXPECT_TRUE(j.at("layers").is_number_integer());
  EXPECT_EQ(j.at("layers"), config.layers);
  EXPECT_EQ(j.at("fusion"), static_cast<int64_t>(tcdiff::FusionMode::kCountAgnostic));
  EXPECT_TRUE(j.at("use_footwork_adaptor").is_boolean());
  EXPECT_TRUE(j.at("dropout").is_number_float());
  EXPECT_EQ(config_json(dbn::DbnConfig::tiny()).at("blocks").dump(), std::to_string(dbn::DbnConfig::tiny().blocks));
}

}  // namespace
}  // namespace troupe::model
