#include "generate/models.h"

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <utility>

#include <spdlog/spdlog.h>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/input.h"
#include "generate/model_files.h"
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

ModelDescription read_description(const std::string& dir) {
  const std::string path = (fs::path(dir) / "model.json").string();
  if (!fs::exists(path)) fail_file(dir, "not a Troupe model directory (no model.json)");
  return parse_model_description(read_text_file(path, kMaxModelJsonBytes, "a model description (JSON)"), path);
}

// Version 1 only: libtorch's loader trusts its input (docs/reliability.md), so the user is told once.
void warn_libtorch_read(const std::string& dir) {
  spdlog::warn("{}: a version-1 model folder, read through libtorch's loader, which is not safe on untrusted "
               "files; `troupe model convert` rewrites it as version {}",
               dir, kModelVersion);
}

}  // namespace

Models load_models(const std::string& dir) {
  ModelDescription description = read_description(dir);
  const int version = description.version;
  if (in_libtorch_archives(version)) warn_libtorch_read(dir);
  Models models{description.id, load_dbn_file((fs::path(dir) / dbn_file_name(version)).string(), version),
                load_denoiser_file((fs::path(dir) / denoiser_file_name(version)).string(), version),
                std::move(description.card)};
  const auto& a = models.dbn.data;
  const auto& b = models.motion.data;
  if (a.features != b.features || a.window != b.window) {
    fail_file(dir, "its DBN and denoiser were trained on different music features or windows");
  }
  models.dbn.model->eval();
  models.motion.model->eval();
  return models;
}

void pack_models(const dbn::TrainedDbn& navigator, const tcdiff::TrainedMotion& denoiser, const std::string& out_dir,
                 const std::string& id, const nlohmann::json& card) {
  fs::create_directories(out_dir);
  save_dbn_file((fs::path(out_dir) / dbn_file_name(kModelVersion)).string(), navigator);
  save_denoiser_file((fs::path(out_dir) / denoiser_file_name(kModelVersion)).string(), denoiser);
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

void convert_models(const std::string& in_dir, const std::string& out_dir) {
  const Models models = load_models(in_dir);
  pack_models(models.dbn, models.motion, out_dir, models.id, models.card);
}

std::string default_model_dir() {
  if (const char* env = std::getenv("TROUPE_MODEL")) return env;
  return TROUPE_BUNDLED_MODEL_DIR;
}

}  // namespace troupe::generate
