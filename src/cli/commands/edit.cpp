// `troupe edit DIR --out NEW [--dancers 1,3] [--from T] [--to T] [--parts upper|lower|body]
// [--formation PLAN.json] [--extend S --song FILE] [--trim]`: a generate output with part of it
// regenerated (or continued, or cut) and the rest kept bit for bit (generate/edit.h,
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
#include "control/plan.h"

namespace troupe::cli {
namespace {

using Clock = std::chrono::steady_clock;

struct Options {
  std::string dir, out, model = generate::default_model_dir(), device = "cpu";
  std::vector<int64_t> dancers;
  std::string from, to, parts = "body";
  std::string formation, extend, song;
  bool trim = false;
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
  if (!opt.extend.empty()) request.extend_seconds = control::BeatGrid{}.time_of(opt.extend, "--extend");
  auto& sampling = request.sampling;
  // Another take by default: the old dance's seed plus one.
  sampling.seed = opt.seed ? *opt.seed : report.value("seed", uint64_t{0}) + 1;
  const auto old_sampling = report.value("sampling", nlohmann::json::object());
  sampling.sampling_steps = opt.steps > 0 ? opt.steps : old_sampling.value("steps", sampling.sampling_steps);
  sampling.guidance_weight = old_sampling.value("guidance_weight", sampling.guidance_weight);
  sampling.eta = old_sampling.value("eta", sampling.eta);
  sampling.foot_lock = !opt.no_foot_lock;
  sampling.device = device;
  return request;
}

// Refuses options that do not go together, before anything is read.
void check_combinations(const Options& opt) {
  if (!opt.song.empty() && opt.extend.empty()) throw Error("--song is the longer song to --extend on: give --extend too");
  if (!opt.extend.empty() && opt.song.empty())
    throw Error("--extend needs music for the new part: --song with a longer file of the dance's song");
  if (!opt.trim) return;
  if (!opt.dancers.empty() || !opt.formation.empty() || !opt.extend.empty() || opt.parts != "body")
    throw Error("--trim only cuts the dance to --from/--to: leave --dancers, --parts, --formation and --extend out");
  if (opt.from.empty() && opt.to.empty()) throw Error("--trim needs --from or --to");
}

// What is written, with the song it is danced to.
struct Outcome {
  generate::Dance dance;
  audio::Audio song;
  control::BeatGrid grid;  // the song's
  nlohmann::json record;
  uint64_t seed = 0;
};

Outcome trimmed(const Options& opt, const generate::DanceFolder& folder, const generate::Models& models) {
  auto t = generate::trim_dance(folder, opt.from.empty() ? std::nullopt : std::optional(opt.from),
                                opt.to.empty() ? std::nullopt : std::optional(opt.to),
                                generate::song_beat_grid(folder.song), models.motion.data.window);
  const control::BeatGrid grid = generate::song_beat_grid(t.song);
  return {std::move(t.dance), std::move(t.song), grid, std::move(t.record), folder.report.value("seed", uint64_t{0})};
}

Outcome edited(const Options& opt, const generate::DanceFolder& folder, generate::Models& models,
               const torch::Device& device) {
  generate::EditRequest request = edit_request(opt, folder.report, device);
  const audio::Audio song = opt.song.empty() ? folder.song : audio::decode_file(opt.song);
  const control::BeatGrid grid = generate::song_beat_grid(song);
  if (!opt.formation.empty())
    request.plan = control::load_plan(opt.formation, static_cast<int>(folder.motion.dancers()), grid);
  auto edit = generate::edit_dance(folder, song, models, request, grid);
  // An extension's music is the longer song up to the dance's new end.
  const audio::Audio music = opt.extend.empty() ? song : generate::music_of_frames(song, 0, edit.dance.frames());
  return {std::move(edit.dance), music, grid, std::move(edit.record), request.sampling.seed};
}

void print_summary(const Options& opt, const nlohmann::json& record) {
  std::cout << opt.out << ": ";
  if (record.contains("trimmed")) {
    std::cout << "the dance from " << record["from_s"].get<double>() << " s to " << record["to_s"].get<double>() << " s";
  } else {
    std::cout << "regenerated " << record["parts"].get<std::string>() << " of dancers " << record["dancers"].dump()
              << " from " << record["from_s"].get<double>() << " s to " << record["to_s"].get<double>() << " s (seed "
              << record["seed"].get<uint64_t>() << ")";
  }
  std::cout << "\n  open " << generate::viewer_path(opt.out) << "\n";
}

void run(const Options& opt, const GlobalOptions& global) {
  namespace fs = std::filesystem;
  const torch::Device device = model::parse_device(opt.device);
  check_combinations(opt);
  std::error_code same_error;
  if (fs::exists(opt.out) && fs::equivalent(opt.dir, opt.out, same_error))
    fail_file(opt.out, "--out must be a new folder: the edit keeps DIR as it is");
  const auto start = Clock::now();
  const generate::DanceFolder folder = generate::read_dance_folder(opt.dir);
  generate::Models models = generate::load_models(opt.model);
  Outcome outcome = opt.trim ? trimmed(opt, folder, models) : edited(opt, folder, models, device);

  const auto& old_group = folder.report.value("group", nlohmann::json::object());
  const std::string song_name = opt.song.empty() ? folder.report.value("song", folder.dir) : opt.song;
  generate::ReportContext context{models.id, song_name, outcome.seed,
                                  old_group.value("min_distance_threshold_m", 0.5), {}, {}};
  const auto old_sampling = folder.report.value("sampling", nlohmann::json::object());
  context.sampling_steps = opt.steps > 0 ? opt.steps : old_sampling.value("steps", context.sampling_steps);
  context.guidance_weight = old_sampling.value("guidance_weight", context.guidance_weight);
  context.eta = old_sampling.value("eta", context.eta);
  for (const double t : outcome.grid.beat_times)
    context.beat_frames.push_back(static_cast<int64_t>(std::lround(t * generate::kFps)));
  context.seconds["edit"] = std::chrono::duration<double>(Clock::now() - start).count();
  nlohmann::json report = generate::dance_report(outcome.dance, context);
  report["edit"] = outcome.record;
  report["edits"] = folder.report.value("edits", nlohmann::json::array());
  report["edits"].push_back(outcome.record);
  generate::write_output(opt.out, outcome.dance, outcome.song, report, context.close_distance, !opt.no_blend);
  if (opt.json) {
    std::cout << report.dump(2) << "\n";
  } else if (!global.quiet) {
    print_summary(opt, outcome.record);
  }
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
  cmd->add_option("--formation", opt->formation,
                  "New floor paths over the span: a formation plan for every dancer (docs/formation_plans.md)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--extend", opt->extend, "Continue the dance by this many seconds (e.g. 30s), on --song");
  cmd->add_option("--song", opt->song, "For --extend: the dance's song in a longer file")->check(CLI::ExistingFile);
  cmd->add_flag("--trim", opt->trim, "Cut the dance and its music to --from/--to, regenerating nothing");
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
