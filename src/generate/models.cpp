#include "generate/models.h"

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/input.h"
#include "model/dbn/checkpoint.h"
#include "model/tcdiff/checkpoint.h"
#include "model/common/checkpoint.h"

namespace troupe::generate {

namespace fs = std::filesystem;

int64_t Models::min_dancers() const {
  const auto& c = motion.model->config();
  const bool fixed_count = c.fusion == tcdiff::FusionMode::kPaper && motion.data.pad_to == 0;
  return fixed_count ? c.dancers : 1;
}

void Models::to(const torch::Device& device) {
  dbn.model->to(device);
  motion.model->to(device);
}

int64_t Models::denoiser_dancers(int64_t dancers) const {
  const auto& c = motion.model->config();
  return c.fusion == tcdiff::FusionMode::kPaper ? c.dancers : dancers;
}

int64_t Models::max_dancers() const {
  const auto& c = motion.model->config();
  const int64_t denoiser = c.fusion == tcdiff::FusionMode::kPaper ? c.dancers : c.max_dancers;
  return std::min(denoiser, dbn.model->config().max_dancers);
}

namespace {

constexpr size_t kMaxModelJsonBytes = size_t{1} << 20;  // a few hundred bytes; a card at most kilobytes

std::string read_model_id(const std::string& dir) {
  const std::string path = (fs::path(dir) / "model.json").string();
  if (!fs::exists(path)) fail_file(dir, "not a Troupe model directory (no model.json)");
  return parse_model_description(read_text_file(path, kMaxModelJsonBytes, "a model description (JSON)"), path);
}

const model::CheckpointFormat kDbnFile{"troupe-model-dbn", kModelVersion};
const model::CheckpointFormat kMotionFile{"troupe-model-motion", kModelVersion};

dbn::TrainedDbn load_dbn_file(const std::string& path) {
  return model::load_checkpoint(path, kDbnFile, [](torch::serialize::InputArchive& archive) {
    return dbn::TrainedDbn{dbn::load_dbn(archive), model::TrainingData::load(archive),
                             model::read_int(archive, "run.step")};
  });
}

tcdiff::TrainedMotion load_motion_file(const std::string& path) {
  return model::load_checkpoint(path, kMotionFile, [](torch::serialize::InputArchive& archive) {
    return tcdiff::TrainedMotion{tcdiff::load_denoiser(archive), model::TrainingData::load(archive),
                                model::read_int(archive, "run.step")};
  });
}

}  // namespace

Models load_models(const std::string& dir) {
  Models models{read_model_id(dir), load_dbn_file((fs::path(dir) / "dbn.pt").string()),
                load_motion_file((fs::path(dir) / "motion.pt").string())};
  const auto& a = models.dbn.data;
  const auto& b = models.motion.data;
  if (a.features != b.features || a.window != b.window) {
    fail_file(dir, "dbn.pt and motion.pt were trained on different music features or windows");
  }
  models.dbn.model->eval();
  models.motion.model->eval();
  return models;
}

void pack_models(const dbn::TrainedDbn& navigator, const tcdiff::TrainedMotion& denoiser, const std::string& out_dir,
                 const std::string& id, const nlohmann::json& card) {
  fs::create_directories(out_dir);
  model::save_checkpoint((fs::path(out_dir) / "dbn.pt").string(), kDbnFile, [&](torch::serialize::OutputArchive& a) {
    dbn::save_dbn(a, navigator.model);
    navigator.data.save(a);
    model::write_int(a, "run.step", navigator.steps);
  });
  model::save_checkpoint((fs::path(out_dir) / "motion.pt").string(), kMotionFile,
                         [&](torch::serialize::OutputArchive& a) {
                           tcdiff::save_denoiser(a, denoiser.model);
                           denoiser.data.save(a);
                           model::write_int(a, "run.step", denoiser.steps);
                         });
  nlohmann::json full_card = card;
  full_card["features"] = navigator.data.features == audio::FeatureSet::kEdge35 ? "edge35" : "bailando438";
  full_card["window"] = navigator.data.window;
  full_card["dbn"] = {{"steps", navigator.steps}, {"config", model::config_json(navigator.model->config())}};
  full_card["motion"] = {{"steps", denoiser.steps},
                         {"config", model::config_json(denoiser.model->config())}};
  const nlohmann::json description = {
      {"format", kModelFormat}, {"version", kModelVersion}, {"id", id}, {"card", full_card}};
  write_file_atomically((fs::path(out_dir) / "model.json").string(),
                        [&](std::ostream& out) { out << description.dump(2) << "\n"; });
  load_models(out_dir);  // what was written must load
}

std::string default_model_dir() {
  if (const char* env = std::getenv("TROUPE_MODEL")) return env;
  return TROUPE_BUNDLED_MODEL_DIR;
}

}  // namespace troupe::generate
