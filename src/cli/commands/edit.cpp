// `troupe edit DIR --out NEW [--dancers 1,3] [--from T] [--to T] [--parts upper|lower|body]`: a
// generate output with part of it regenerated and the rest kept bit for bit (generate/edit.h,
// docs/editing.md). NEW is a whole output folder like generate's.
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/progress.h"
#include "core/error.h"
#include "generate/edit.h"
#include "generate/output.h"
#include "generate/report.h"
#include "model/common/device.h"

namespace troupe::cli {
namespace {

using Clock = std::chrono::steady_clock;

struct Options {
  std::string dir, out, model = generate::default_model_dir(), device = "cpu";
  std::vector<int64_t> dancers;
  std::string from, to, parts = "body";
  double margin = 0.25;
  std::optional<uint64_t> seed;
  int64_t steps = 0;
  bool json = false, no_blend = false, no_foot_lock = false;
};

generate::EditRequest edit_request(const Options& opt, const nlohmann::json& report, const torch::Device& device) {
  generate::EditRequest request;
  request.dancers = opt.dancers;
  if (!opt.from.empty()) request.from = opt.from;
  if (!opt.to.empty()) request.to = opt.to;
  request.parts = generate::parse_body_parts(opt.parts);
  request.margin_seconds = opt.margin;
  auto& sampling = request.sampling;
  // Another take by default: the old dance's seed plus one.
  sampling.seed = opt.seed ? *opt.seed : report.value("seed", uint64_t{0}) + 1;
  const auto old_sampling = report.value("sampling", nlohmann::json::object());
  sampling.sampling_steps = opt.steps > 0 ? opt.steps : old_sampling.value("steps", sampling.sampling_steps);
  sampling.guidance_weight = old_sampling.value("guidance_weight", sampling.guidance_weight);
  sampling.foot_lock = !opt.no_foot_lock;
  sampling.device = device;
  return request;
}

void run(const Options& opt, const GlobalOptions& global) {
  namespace fs = std::filesystem;
  const torch::Device device = model::parse_device(opt.device);
  std::error_code same_error;
  if (fs::exists(opt.out) && fs::equivalent(opt.dir, opt.out, same_error))
    fail_file(opt.out, "--out must be a new folder: the edit keeps DIR as it is");
  const auto start = Clock::now();
  const generate::DanceFolder folder = generate::read_dance_folder(opt.dir);
  const generate::EditRequest request = edit_request(opt, folder.report, device);
  generate::Models models = generate::load_models(opt.model);
  const control::BeatGrid grid = generate::song_beat_grid(folder.song);
  generate::EditResult edit = generate::edit_dance(folder, models, request, grid);

  const auto& old_group = folder.report.value("group", nlohmann::json::object());
  generate::ReportContext context{models.id, folder.report.value("song", folder.dir), request.sampling.seed,
                                  old_group.value("min_distance_threshold_m", 0.5), {}, {}};
  context.sampling_steps = request.sampling.sampling_steps;
  context.guidance_weight = request.sampling.guidance_weight;
  for (const double t : grid.beat_times) context.beat_frames.push_back(static_cast<int64_t>(std::lround(t * generate::kFps)));
  context.seconds["edit"] = std::chrono::duration<double>(Clock::now() - start).count();
  nlohmann::json report = generate::dance_report(edit.dance, context);
  report["edit"] = edit.record;
  report["edits"] = folder.report.value("edits", nlohmann::json::array());
  report["edits"].push_back(edit.record);
  generate::write_output(opt.out, edit.dance, folder.song, report, context.close_distance, !opt.no_blend);
  if (opt.json) {
    std::cout << report.dump(2) << "\n";
    return;
  }
  if (global.quiet) return;
  std::cout << opt.out << ": regenerated " << edit.record["parts"].get<std::string>() << " of dancers "
            << edit.record["dancers"].dump() << " from " << edit.record["from_s"].get<double>() << " s to "
            << edit.record["to_s"].get<double>() << " s (seed " << request.sampling.seed << ")\n  open "
            << generate::viewer_path(opt.out) << "\n";
}

}  // namespace

void add_edit_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand("edit", "Regenerate part of a dance (dancers, a time span, body parts), keep the rest");
  auto opt = std::make_shared<Options>();
  cmd->add_option("dir", opt->dir, "A troupe generate (or edit) output folder")->required();
  cmd->add_option("--out", opt->out, "The new output folder (written atomically)")->required();
  cmd->add_option("--dancers", opt->dancers, "Dancers to regenerate, 0-based, e.g. 1,3 (default: all)")
      ->delimiter(',');
  cmd->add_option("--from", opt->from, "Span start: seconds (12.5 or 12.5s), bar:N or beat:N (default: the start)");
  cmd->add_option("--to", opt->to, "Span end, the same way (default: the end)");
  cmd->add_option("--parts", opt->parts, "Joints to regenerate: upper, lower or body")->capture_default_str();
  cmd->add_option("--margin", opt->margin, "Seconds blended on each side of the span (0 to 0.5)")->capture_default_str();
  cmd->add_option("--seed", opt->seed, "Random seed of the new take (default: the old dance's seed + 1)");
  cmd->add_option("--steps", opt->steps, "DDIM steps per window (default: the old dance's)")->check(CLI::Range(1, 1000));
  cmd->add_option("--model", opt->model, "Model directory (default: the bundled model, or $TROUPE_MODEL)");
  add_device_option(*cmd, opt->device);
  cmd->add_flag("--no-foot-lock", opt->no_foot_lock, "Leave the regenerated feet as the model writes them");
  cmd->add_flag("--json", opt->json, "Print report.json instead of a summary");
  cmd->add_flag("--no-blend", opt->no_blend, "Skip the Blender files (exports/dance.blend and .fbx)");
  cmd->callback([opt, &global] { run(*opt, global); });
}

}  // namespace troupe::cli
