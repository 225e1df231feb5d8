#include "model/dbn/config.h"

#include "core/error.h"

namespace troupe::dbn {
namespace {

void require(bool ok, const std::string& problem) {
  if (!ok) throw Error("DBN config: " + problem);
}

}  // namespace

void DbnConfig::validate() const {
  require(window >= 1, "window must be >= 1");
  require(step >= 1 && step <= window, "step must be in 1..window");
  require(music_dim >= 1, "music_dim must be >= 1");
  require(max_dancers >= 1, "max_dancers must be >= 1");
  require(hidden >= 1 && heads >= 1 && hidden % heads == 0, "hidden must be a positive multiple of heads");
  require(lstm_layers >= 1 && music_hidden >= 1 && blocks >= 1 && mlp_ratio >= 1,
          "lstm_layers, music_hidden, blocks and mlp_ratio must be >= 1");
  require(dropout >= 0.0 && dropout < 1.0, "dropout must be in [0, 1)");
  require(lambda_velocity >= 0.0 && lambda_distcon >= 0.0, "loss weights must be >= 0");
  require(distcon_pairs == DistConPairs::kAll || distcon_pairs == DistConPairs::kAdjacent,
          "distcon_pairs must be all (0) or adjacent (1)");
  require(savgol_window >= 1 && savgol_window % 2 == 1 && savgol_window <= 999, "savgol_window must be odd, at most 999");
  require(savgol_order >= 0 && savgol_order < savgol_window, "savgol_order must be in 0..savgol_window-1");
}

double DbnConfig::min_weight_count() const {
  const double h = static_cast<double>(hidden), m = static_cast<double>(music_hidden);
  const double lstm = static_cast<double>(lstm_layers) * 4 * h * h;  // the recurrent matrices alone
  const double music = static_cast<double>(music_dim) * m + m * m + m * h;
  const double block =
      4 * h * h + static_cast<double>(heads) * static_cast<double>(window) + 2 * static_cast<double>(mlp_ratio) * h * h;
  const double decoder = 4 * h * h + 4 * h * h + 2 * h * h + 2 * h;
  return lstm + music + static_cast<double>(max_dancers) * h + static_cast<double>(blocks) * block + decoder;
}

DbnConfig DbnConfig::paper() { return DbnConfig{}; }

DbnConfig DbnConfig::small() {
  DbnConfig c;
  c.window = 60;
  c.step = 15;
  c.hidden = 32;
  c.lstm_layers = 2;
  c.music_hidden = 64;
  c.blocks = 3;
  c.heads = 4;
  return c;
}

DbnConfig DbnConfig::tiny() {
  DbnConfig c;
  c.window = 16;
  c.step = 4;
  c.max_dancers = 6;
  c.hidden = 16;
  c.lstm_layers = 1;
  c.music_hidden = 16;
  c.blocks = 2;
  c.heads = 2;
  c.mlp_ratio = 2;
  c.dropout = 0.0;
  c.savgol_window = 7;
  c.savgol_order = 2;
  return c;
}

DbnConfig DbnConfig::preset(const std::string& name) {
  if (name == "paper") return paper();
  if (name == "small") return small();
  if (name == "tiny") return tiny();
  throw Error("unknown DBN config '" + name + "' (expected tiny, small or paper)");
}

}  // namespace troupe::dbn
