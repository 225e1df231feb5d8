// `troupe features IN --set edge35|bailando438 --out OUT.npy`: music features of a whole file,
// treated as one slice, as a float32 (frames, 35|438) array.
#include <spdlog/spdlog.h>

#include <memory>

#include "audio/features.h"
#include "cli/commands.h"
#include "core/npy.h"

namespace troupe::cli {

void add_features_command(CLI::App& app, const GlobalOptions&) {
  auto* cmd = app.add_subcommand("features", "Compute music features of a whole audio file (.npy, frames x dims)");
  struct Options {
    std::string input;
    std::string set = "edge35";
    std::string output;
  };
  auto opt = std::make_shared<Options>();  // outlives this function: CLI11 writes into it at parse time
  cmd->add_option("input", opt->input, "Audio file (wav, flac, ogg, mp3; any rate and channel count)")->required();
  cmd->add_option("--set", opt->set, "edge35 (the paper's 35-d, 30 fps) or bailando438 (official code's 438-d, 60 fps)")
      ->check(CLI::IsMember({"edge35", "bailando438"}))
      ->capture_default_str();
  cmd->add_option("--out", opt->output, "Output .npy: float32, shape (frames, 35|438), written atomically")->required();
  cmd->callback([opt] {
    const audio::Matrix f = audio::file_features(opt->input, audio::parse_feature_set(opt->set));
    const std::vector<float> values(f.data.begin(), f.data.end());
    write_npy_float32(opt->output, {f.rows, f.cols}, values.data());
    spdlog::info("{}: {} frames x {} ({}) -> {}", opt->input, f.rows, f.cols, opt->set, opt->output);
  });
}

}  // namespace troupe::cli
