// Model directories as users share them: a model.json that is not what it should be is one
// error naming it, whatever its numbers are.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "../dataset/dataset_test_util.h"
#include "common/error_of.h"
#include "generate/models.h"
#include "model/common/checkpoint.h"

namespace troupe::generate {
namespace {

namespace fs = std::filesystem;

// A copy of the bundled model's networks beside `description` as model.json.
std::string model_dir(const testing::TempDir& dir, const std::string& description) {
  const fs::path root = dir / "model";
  fs::remove_all(root);
  fs::create_directories(root);
  for (const char* file : {"dbn.npz", "denoiser.npz"}) fs::copy_file(fs::path(default_model_dir()) / file, root / file);
  std::ofstream(root / "model.json") << description;
  return root.string();
}

TEST(ModelDir, AMalformedDescriptionIsOneErrorNamingIt) {
  const testing::TempDir dir("model_dir");
  EXPECT_EQ(load_models(model_dir(dir, R"({"format": "troupe-model", "version": 2, "id": "mine"})")).id, "mine");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"format": "troupe-model", "version": 1e300, "id": "x"})", "\"version\" is not an integer"},
      {R"({"format": "troupe-model", "version": 1.5, "id": "x"})", "\"version\" is not an integer"},
      {R"({"format": "troupe-model", "version": 3, "id": "x"})", "model format version 3, this build reads versions 1 to 2"},
      {R"({"format": "troupe-model", "version": 0, "id": "x"})", "model format version 0, this build reads versions 1 to 2"},
      {R"({"format": "troupe-model", "version": 2, "id": 7})", "malformed model description"},
      {R"({"format": "troupe-model", "version": 2, "id": "x", "card": 7})", "\"card\" is not an object"},
      {R"({"format": "other", "version": 2, "id": "x"})", "not a Troupe model description"},
      {R"([1, 2])", "not a Troupe model description"},
      {"{", "malformed model description"}};
  for (const auto& [text, problem] : cases) {
    const std::string dir_path = model_dir(dir, text);
    const std::string message = testing::error_of([&] { load_models(dir_path); });
    EXPECT_NE(message.find(dir_path + "/model.json: "), std::string::npos) << text << ": " << message;
    EXPECT_NE(message.find(problem), std::string::npos) << text << ": " << message;
  }
}

void expect_same_parameters(const torch::nn::Module& x, const torch::nn::Module& y) {
  const auto px = x.named_parameters(), py = y.named_parameters();
  ASSERT_EQ(px.size(), py.size());
  for (const auto& p : px) EXPECT_TRUE(torch::equal(p.value(), py[p.key()])) << p.key();
}

void expect_same_networks(const Models& a, const Models& b) {
  expect_same_parameters(*a.dbn.model, *b.dbn.model);
  expect_same_parameters(*a.motion.model, *b.motion.model);
  EXPECT_TRUE(torch::equal(a.motion.data.normalizer.scale(), b.motion.data.normalizer.scale()));
  EXPECT_EQ(a.dbn.steps, b.dbn.steps);
  EXPECT_EQ(a.motion.steps, b.motion.steps);
}

// A version-1 folder as `troupe model pack` wrote it before version 2: the networks in libtorch
// archives, dbn.pt and motion.pt.
void write_version_1_folder(const Models& models, const fs::path& root) {
  fs::create_directories(root);
  model::save_checkpoint((root / "dbn.pt").string(), {"troupe-model-dbn", 1}, [&](torch::serialize::OutputArchive& a) {
    dbn::save_dbn(a, models.dbn.model);
    models.dbn.data.save(a);
    model::write_int(a, "run.step", models.dbn.steps);
  });
  model::save_checkpoint((root / "motion.pt").string(), {"troupe-model-motion", 1}, [&](torch::serialize::OutputArchive& a) {
    tcdiff::save_denoiser(a, models.motion.model);
    models.motion.data.save(a);
    model::write_int(a, "run.step", models.motion.steps);
  });
  std::ofstream(root / "model.json") << nlohmann::json{{"format", "troupe-model"}, {"version", 1}, {"id", "old-one"},
                                                       {"card", {{"data", "what it was trained on"}}}}
                                            .dump();
}

// Folders packed before version 2 still load, and `troupe model convert` rewrites them as .npz
// with the same networks, id and card.
TEST(ModelDir, AVersionOneFolderLoadsAndConvertsToTheSameNetworks) {
  const testing::TempDir dir("model_dir_v1");
  const Models bundled = load_models(default_model_dir());
  write_version_1_folder(bundled, dir / "v1");
  const Models old = load_models((dir / "v1").string());
  EXPECT_EQ(old.id, "old-one");
  expect_same_networks(old, bundled);

  convert_models((dir / "v1").string(), (dir / "v2").string());
  std::ifstream description_file(dir / "v2" / "model.json");
  const auto description = nlohmann::json::parse(description_file);
  EXPECT_EQ(description["version"], kModelVersion);
  EXPECT_EQ(description["card"]["data"], "what it was trained on");
  EXPECT_FALSE(fs::exists(dir / "v2" / "dbn.pt"));
  const Models converted = load_models((dir / "v2").string());
  EXPECT_EQ(converted.id, "old-one");
  expect_same_networks(converted, bundled);
}

}  // namespace
}  // namespace troupe::generate
