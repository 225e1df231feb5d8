// Model directories as users share them: a model.json that is not what it should be is one
// error naming it, whatever its numbers are.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "../dataset/dataset_test_util.h"
#include "common/error_of.h"
#include "generate/models.h"

namespace troupe::generate {
namespace {

namespace fs = std::filesystem;

// A copy of the bundled model's networks beside `description` as model.json.
std::string model_dir(const testing::TempDir& dir, const std::string& description) {
  const fs::path root = dir / "model";
  fs::remove_all(root);
  fs::create_directories(root);
  for (const char* file : {"dbn.pt", "motion.pt"}) fs::copy_file(fs::path(default_model_dir()) / file, root / file);
  std::ofstream(root / "model.json") << description;
  return root.string();
}

TEST(ModelDir, AMalformedDescriptionIsOneErrorNamingIt) {
  const testing::TempDir dir("model_dir");
  EXPECT_EQ(load_models(model_dir(dir, R"({"format": "troupe-model", "version": 1, "id": "mine"})")).id, "mine");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"format": "troupe-model", "version": 1e300, "id": "x"})", "\"version\" is not an integer"},
      {R"({"format": "troupe-model", "version": 1.5, "id": "x"})", "\"version\" is not an integer"},
      {R"({"format": "troupe-model", "version": 2, "id": "x"})", "model format version 2, this build reads version 1"},
      {R"({"format": "troupe-model", "version": 1, "id": 7})", "malformed model description"},
      {R"({"format": "other", "version": 1, "id": "x"})", "not a Troupe model description"},
      {R"([1, 2])", "not a Troupe model description"},
      {"{", "malformed model description"}};
  for (const auto& [text, problem] : cases) {
    const std::string dir_path = model_dir(dir, text);
    const std::string message = testing::error_of([&] { load_models(dir_path); });
    EXPECT_NE(message.find(dir_path + "/model.json: "), std::string::npos) << text << ": " << message;
    EXPECT_NE(message.find(problem), std::string::npos) << text << ": " << message;
  }
}

}  // namespace
}  // namespace troupe::generate
