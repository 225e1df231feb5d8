// `troupe generate SONG --dancers C [--formation PLAN.json] --out DIR` and `troupe demo`: a
// whole-song group dance into an output folder (generate/output.h), with a progress bar per
// stage and a summary (or --json report) on stdout.
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>

#include "audio/features.h"
#include "audio/slice.h"
#include "cli/commands.h"
#include "cli/progress.h"
#include "control/plan.h"
#include "core/error.h"
#include "generate/output.h"
#include "generate/report.h"
#include "model/common/device.h"
#include "synth/music.h"

namespace troupe::cli {

namespace {

using Clock = std::chrono::steady_clock;

struct Options {
  std::string song, out, plan, model = generate::default_model_dir();
  generate::GenerateOptions generate;
  bool json = false;
  bool no_blend = false;
  std::string device = "cpu";
  std::string start_pose;  // --start-pose file, read into generate.start_pose
  int64_t start_frame = 0;
};

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

void print_summary(const nlohmann::json& report, const std::string& out) {
  const auto& group = report["group"];
  std::cout << out << ": " << report["dancers"] << " dancers, " << report["frames"] << " frames ("
            << report["frames"].get<double>() / generate::kFps << " s), model " << report["model"].get<std::string>()
            << "\n  min root distance " << group["min_root_distance_m"].get<double>() << " m ("
            << group["frames_below_min_distance"] << " frames below " << group["min_distance_threshold_m"].get<double>()
            << " m), foot skate " << group["foot_skate_mps"].get<double>() << " m/s, beat alignment "
            << group["beat_alignment"].get<double>() << "\n  open " << generate::viewer_path(out) << "\n";
}

// Song -> output folder; what both commands do once they have a song.
void run(const audio::Audio& song, const std::string& source, Options& opt, const std::string& plan_text,
         const GlobalOptions& global) {
  std::map<std::string, double> seconds;
  auto start = Clock::now();
  generate::Models models = generate::load_models(opt.model);
  seconds["load_model"] = seconds_since(start);
  if (!opt.start_pose.empty()) opt.generate.start_pose = generate::read_start_pose(opt.start_pose, 0, opt.start_frame);

  start = Clock::now();
  const control::BeatGrid grid = generate::song_beat_grid(song);
  seconds["beats"] = seconds_since(start);
  if (!opt.plan.empty() || !plan_text.empty()) {  // an empty plan file is an error, not "no plan"
    const std::string name = opt.plan.empty() ? "demo plan" : opt.plan;
    opt.generate.plan = control::parse_plan(plan_text, name, static_cast<int>(opt.generate.dancers), grid);
  }
  auto bar = std::make_shared<ProgressBar>("dancing", 1, global.quiet || opt.json);
  opt.generate.progress = [bar, &global, &opt](const std::string& stage, size_t done, size_t total) {
    if (stage != "motion") return;
    if (done == 1) *bar = ProgressBar("motion windows", total, global.quiet || opt.json);
    bar->update(done);
  };
  generate::Dance dance = generate::generate_dance(song, source, models, opt.generate);
  bar->finish();
  for (const auto& [stage, s] : dance.seconds) seconds[stage] = s;

  generate::ReportContext context{models.id, source, opt.generate.seed, opt.generate.floor_limits.min_distance, {}, seconds};
  context.sampling_steps = opt.generate.sampling_steps;
  context.guidance_weight = opt.generate.guidance_weight;
  context.eta = opt.generate.eta;
  for (const double t : grid.beat_times) context.beat_frames.push_back(static_cast<int64_t>(std::lround(t * generate::kFps)));
  start = Clock::now();
  nlohmann::json report = generate::dance_report(dance, context);
  if (opt.generate.start_pose) report["start_pose"] = {{"file", opt.start_pose}, {"frame", opt.start_frame}};
  generate::write_output(opt.out, dance, song, report, opt.generate.floor_limits.min_distance, !opt.no_blend);
  report["timings_s"]["output"] = seconds_since(start);
  if (opt.json) {
    std::cout << report.dump(2) << "\n";
  } else {
    print_summary(report, opt.out);
  }
}

void add_common_options(CLI::App* cmd, const std::shared_ptr<Options>& opt) {
  cmd->add_option("--seed", opt->generate.seed, "Random seed: the same seed gives the same dance")->capture_default_str();
  cmd->add_option("--steps", opt->generate.sampling_steps, "Diffusion (DDIM) steps per window")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--guidance", opt->generate.guidance_weight,
                  "Classifier-free guidance weight: 1 follows the music as trained, more follows it harder")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  cmd->add_option("--eta", opt->generate.eta,
                  "DDIM's noise: 1 (the official sampler) adds DDPM's posterior noise each step, 0 none")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--precision", opt->generate.precision,
                  "The motion model's number format while sampling: fp32 (default) or bf16 (faster on CPUs with "
                  "AVX-512 BF16)")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, diffusion::Precision>{{"fp32", diffusion::Precision::kFp32},
                                                      {"bf16", diffusion::Precision::kBf16}})
                     .description(""))
      ->type_name("fp32|bf16");
  cmd->add_option("--overlap", opt->generate.overlap_frames,
                  "Frames each motion window shares with the previous one (inpainted, then cross-faded)")
      ->capture_default_str();
  cmd->add_option("--model", opt->model, "Model directory (default: the bundled model, or $TROUPE_MODEL)");
  add_device_option(*cmd, opt->device);
  cmd->add_option("--min-distance", opt->generate.floor_limits.min_distance,
                  "Closest allowed root distance (m): the DBN's trajectories keep it, the report checks it")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("--foot-lock,!--no-foot-lock", opt->generate.foot_lock,
                "Hold each foot still while the model predicts it on the floor (default: on)");
  cmd->add_option("--start-pose", opt->start_pose,
                  "Every dancer begins in this pose: a motion.npz or an AIOZ-GDance .pkl (its first dancer)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--start-pose-frame", opt->start_frame, "The frame of --start-pose to begin in")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_flag("--json", opt->json, "Print report.json instead of a summary");
  cmd->add_flag("--no-blend", opt->no_blend,
                "Skip the Blender files (exports/dance.blend and .fbx), written when Blender is installed");
}

}  // namespace

void add_generate_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand("generate", "Generate a group dance for a song (motion, music, viewer, exports)");
  auto opt = std::make_shared<Options>();  // outlives this function: CLI11 writes into it at parse time
  cmd->add_option("song", opt->song, "Audio file (wav, flac, ogg, mp3)")->required();
  cmd->add_option("--dancers", opt->generate.dancers, "Number of dancers")->check(CLI::Range(1, 64))->required();
  cmd->add_option("--formation", opt->plan, "Formation plan JSON (docs/formation_plans.md); default: the DBN decides");
  cmd->add_option("--seed-formation", opt->generate.seed_formation, "The DBN's starting formation (a preset name)")
      ->capture_default_str();
  cmd->add_option("--out", opt->out, "Output folder (written atomically)")->required();
  add_common_options(cmd, opt);
  cmd->callback([opt, &global] {
    opt->generate.device = model::parse_device(opt->device);
    const audio::Audio song = audio::decode_file(opt->song);
    run(song, opt->song, *opt, opt->plan.empty() ? "" : control::read_plan_file(opt->plan), global);
  });
}

namespace {

// The demo: a 24-s pop song made by Troupe-Synth (the same samples on every machine) danced by
// four dancers: a line, a V, a swap, a circle, a second swap.
constexpr double kDemoSeconds = 24;
constexpr const char* kDemoPlan = R"({
  "spacing": 1.3,
  "keyframes": [ {"time": 0, "formation": "line"},
                 {"bar": 3, "formation": "v"},
                 {"bar": 8, "formation": "circle"} ],
  "swaps": [ {"dancers": [1, 2], "bar": 5}, {"dancers": [0, 3], "start": 20.0, "end": 22.5} ]
})";

audio::Audio demo_song() {
  synth::SongSpec spec;
  spec.style = synth::Style::kPop;
  spec.bpm = 120;
  spec.seconds = kDemoSeconds;
  spec.seed = 2026;
  const synth::Song song = synth::synthesize_song(spec);
  return {song.samples, song.sample_rate};
}

}  // namespace

void add_demo_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand("demo", "Dance the bundled demo song with four dancers and a formation plan");
  auto opt = std::make_shared<Options>();
  opt->out = "troupe-demo";
  opt->generate.dancers = 4;
  cmd->add_option("--out", opt->out, "Output folder")->capture_default_str();
  add_common_options(cmd, opt);
  cmd->callback([opt, &global] {
    opt->generate.device = model::parse_device(opt->device);
    run(demo_song(), "demo song (Troupe-Synth pop, 120 BPM)", *opt, kDemoPlan, global);
  });
}

}  // namespace troupe::cli
