// `troupe trajectories SONG --dancers C --out traj.json|traj.csv`: the Dance-Beat Navigator
// alone (stage 1 of `troupe generate`): every dancer's floor path for the whole song, held to
// the floor limits, without the slower body motion. The file formats are export/trajectories.h's.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>

#include "cli/commands.h"
#include "core/error.h"
#include "export/trajectories.h"
#include "generate/pipeline.h"
#include "model/common/device.h"

namespace troupe::cli {
namespace {

struct Options {
  std::string song, out, model = generate::default_model_dir();
  generate::GenerateOptions generate;
  bool json = false;
  std::string device = "cpu";
};

// Closest root distance (m) over all frames and pairs; +inf for one dancer.
double closest_approach(const torch::Tensor& floor) {
  const auto d = (floor.unsqueeze(1) - floor.unsqueeze(0)).norm(2, -1);  // (C, C, T)
  const auto others = ~torch::eye(floor.size(0), torch::kBool).unsqueeze(-1).expand_as(d);
  return floor.size(0) < 2 ? std::numeric_limits<double>::infinity() : d.masked_select(others).min().item<double>();
}

double top_speed(const torch::Tensor& floor) {  // m/s
  if (floor.size(1) < 2) return 0.0;
  return (floor.narrow(1, 1, floor.size(1) - 1) - floor.narrow(1, 0, floor.size(1) - 1)).norm(2, -1).max().item<double>() *
         generate::kFps;
}

void run(const Options& opt) {
  generate::GenerateOptions options = opt.generate;
  options.device = model::parse_device(opt.device);
  const std::string extension = std::filesystem::path(opt.out).extension().string();
  if (extension != ".json" && extension != ".csv") fail_file(opt.out, "the output must end in .json or .csv");
  generate::Models models = generate::load_models(opt.model);
  const torch::Tensor floor =
      generate::floor_trajectories(audio::decode_file(opt.song), opt.song, models, options);  // (C, T, 2)
  if (extension == ".json") {
    exporting::write_trajectories_json(opt.out, floor, generate::kFps);
  } else {
    exporting::write_trajectories_csv(opt.out, floor, generate::kFps);
  }
  const nlohmann::json summary = {{"out", opt.out},
                                  {"model", models.id},
                                  {"dancers", floor.size(0)},
                                  {"frames", floor.size(1)},
                                  {"fps", generate::kFps},
                                  {"min_root_distance_m", closest_approach(floor)},
                                  {"max_speed_mps", top_speed(floor)}};
  if (opt.json) {
    std::cout << summary.dump(2) << "\n";
    return;
  }
  std::cout << opt.out << ": " << summary["dancers"] << " dancers, " << summary["frames"] << " frames, closest "
            << summary["min_root_distance_m"].get<double>() << " m, fastest " << summary["max_speed_mps"].get<double>()
            << " m/s\n";
}

}  // namespace

void add_trajectories_command(CLI::App& app, const GlobalOptions&) {
  auto* cmd = app.add_subcommand("trajectories", "Every dancer's floor trajectory for a song, by the Dance-Beat Navigator");
  auto opt = std::make_shared<Options>();  // outlives this function: CLI11 writes into it at parse time
  cmd->add_option("song", opt->song, "Audio file (wav, flac, ogg, mp3)")->required();
  cmd->add_option("--dancers", opt->generate.dancers, "Number of dancers")->check(CLI::Range(1, 64))->required();
  cmd->add_option("--out", opt->out, "Output file: .json or .csv (export/trajectories.h formats)")->required();
  cmd->add_option("--seed-formation", opt->generate.seed_formation, "The starting formation (a preset name)")
      ->capture_default_str();
  cmd->add_option("--model", opt->model, "Model directory (default: the bundled model, or $TROUPE_MODEL)");
  add_device_option(*cmd, opt->device);
  cmd->add_option("--min-distance", opt->generate.floor_limits.min_distance, "Closest allowed root distance (m)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--max-speed", opt->generate.floor_limits.max_speed, "Fastest allowed root speed (m/s)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("--json", opt->json, "Print a JSON summary");
  cmd->callback([opt] { run(*opt); });
}

}  // namespace troupe::cli
