// `troupe data info DIR [--json]` and `troupe data prepare DIR --out CACHE [...]`: datasets in
// the AIOZ-GDance layout (the real one or Troupe-Synth) and the training cache made from them.
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <iostream>
#include <map>
#include <memory>

#include "cli/commands.h"
#include "cli/progress.h"
#include "data/aioz.h"
#include "data/prepare.h"

namespace troupe::cli {

namespace {

struct SplitSummary {
  int64_t sequences = 0, frames = 0;
};

nlohmann::json dataset_summary(const data::DatasetLayout& layout, bool quiet) {
  std::map<int64_t, int64_t> dancer_histogram;
  std::map<std::string, SplitSummary> splits;
  int64_t frames = 0, with_music = 0;
  ProgressBar bar("reading", layout.sequences.size(), quiet);
  for (size_t i = 0; i < layout.sequences.size(); ++i) {
    const auto& files = layout.sequences[i];
    const data::SequenceSize size = data::read_sequence_size(files.motion_path);
    ++dancer_histogram[size.dancers];
    splits[files.split].sequences += 1;
    splits[files.split].frames += size.frames;
    frames += size.frames;
    with_music += !files.music_path.empty();
    bar.update(i + 1);
  }
  bar.finish();
  nlohmann::json j;
  j["root"] = layout.root;
  j["motion_dir"] = layout.motion_dir;
  j["music_dir"] = layout.music_dir;
  j["split_files"] = layout.split_files;
  j["sequences"] = layout.sequences.size();
  j["sequences_with_music"] = with_music;
  j["frames"] = frames;
  j["hours"] = static_cast<double>(frames) / data::kAiozFps / 3600.0;
  for (const auto& [dancers, count] : dancer_histogram) j["dancer_counts"][std::to_string(dancers)] = count;
  for (const auto& [name, s] : splits) j["splits"][name] = {{"sequences", s.sequences}, {"frames", s.frames}};
  return j;
}

void print_summary(const nlohmann::json& j) {
  std::cout << j["root"].get<std::string>() << ": " << j["sequences"] << " sequences (" << j["sequences_with_music"]
            << " with music), " << j["frames"] << " frames, " << j["hours"].get<double>() << " h at 30 fps\n";
  std::cout << "dancers:";
  for (const auto& [dancers, count] : j["dancer_counts"].items()) std::cout << " " << dancers << "x" << count;
  std::cout << "\nsplits:";
  for (const auto& [name, s] : j["splits"].items()) {
    std::cout << " " << name << " " << s["sequences"] << " (" << s["frames"] << " frames)";
  }
  std::cout << "\n";
}

void add_info(CLI::App& data_cmd, const GlobalOptions& global) {
  auto* cmd = data_cmd.add_subcommand("info", "Summarize a dataset: sequences, frames, hours, dancer counts, splits");
  struct Options {
    std::string dir;
    bool json = false;
  };
  auto opt = std::make_shared<Options>();  // outlives this function: CLI11 writes into it at parse time
  cmd->add_option("dir", opt->dir, "Dataset folder in the AIOZ-GDance layout")->required();
  cmd->add_flag("--json", opt->json, "Print JSON");
  cmd->callback([opt, &global] {
    const data::DatasetLayout layout = data::scan_dataset(opt->dir);
    for (const auto& warning : layout.warnings) spdlog::warn("{}", warning);
    const nlohmann::json summary = dataset_summary(layout, global.quiet || opt->json);
    if (opt->json) {
      std::cout << summary.dump(2) << "\n";
    } else {
      print_summary(summary);
    }
  });
}

void add_prepare(CLI::App& data_cmd, const GlobalOptions& global) {
  auto* cmd = data_cmd.add_subcommand("prepare", "Slice a dataset into training windows with music features (a cache)");
  struct Options {
    std::string dir, out, features = "edge35";
    int64_t window = 120, stride = 15, pad_to = 0;
    std::vector<int64_t> dancers;
    bool skip_bad = false;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("dir", opt->dir, "Dataset folder in the AIOZ-GDance layout")->required();
  cmd->add_option("--out", opt->out, "Cache folder (replaced atomically when done)")->required();
  cmd->add_option("--window", opt->window, "Frames per training window (paper 120, official code 150)")
      ->check(CLI::Range(8, 3000))
      ->capture_default_str();
  cmd->add_option("--stride", opt->stride, "Frames between window starts")->check(CLI::Range(1, 3000))->capture_default_str();
  cmd->add_option("--features", opt->features, "edge35 (paper) or bailando438 (official code)")
      ->check(CLI::IsMember({"edge35", "bailando438"}))
      ->capture_default_str();
  cmd->add_option("--dancers", opt->dancers, "Keep only these dancer counts, e.g. 2,3,4,5 (default: all)")
      ->delimiter(',')
      ->check(CLI::Range(1, 64));
  cmd->add_option("--pad-to", opt->pad_to,
                  "Pad every sequence to C dancers (padding is masked out in training); sequences of more are skipped")
      ->check(CLI::Range(1, 64));
  cmd->add_flag("--skip-bad", opt->skip_bad, "Report and skip bad sequences instead of stopping");
  cmd->callback([opt, &global] {
    data::PrepareOptions options;
    options.cache.window = opt->window;
    options.cache.stride = opt->stride;
    options.cache.features = audio::parse_feature_set(opt->features);
    options.cache.dancer_counts = opt->dancers;
    options.cache.pad_to = opt->pad_to;
    options.skip_bad = opt->skip_bad;
    options.threads = torch::get_num_threads();
    auto bar = std::make_shared<ProgressBar>("preparing", 1, global.quiet);
    options.progress = [&global, bar](size_t done, size_t total) {
      if (done == 1) *bar = ProgressBar("preparing", total, global.quiet);
      bar->update(done);
    };
    const data::PrepareReport report = data::prepare_dataset(opt->dir, opt->out, options);
    bar->finish();
    for (const auto& warning : report.warnings) spdlog::warn("{}", warning);
    if (report.up_to_date) {
      spdlog::info("{} is up to date with {}", opt->out, opt->dir);
      return;
    }
    for (const auto& [name, why] : report.skipped) spdlog::warn("skipped {}: {}", name, why);
    std::string windows;
    for (const auto& [split, count] : report.windows) windows += " " + split + " " + std::to_string(count);
    spdlog::info("{}: {} sequences ({} resumed, {} other dancer counts, {} skipped); windows:{}", opt->out,
                 report.sequences, report.resumed, report.filtered, report.skipped.size(), windows);
  });
}

}  // namespace

void add_data_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand("data", "Datasets: summarize (info) and prepare training caches (prepare)");
  cmd->require_subcommand(1);
  add_info(*cmd, global);
  add_prepare(*cmd, global);
}

}  // namespace troupe::cli
