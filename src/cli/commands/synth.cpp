// `troupe synth --out DIR --sequences N --dancers 2,3,4,5 --seconds S --seed K`: writes
// Troupe-Synth, the licence-free group-dance dataset, in the AIOZ-GDance layout.
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <memory>

#include "cli/commands.h"
#include "cli/progress.h"
#include "synth/dataset.h"

namespace troupe::cli {

void add_synth_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand("synth", "Write Troupe-Synth, a synthetic group-dance dataset (AIOZ-GDance layout)");
  struct Options {
    std::string out;
    synth::SynthOptions synth;
  };
  auto opt = std::make_shared<Options>();  // outlives this function: CLI11 writes into it at parse time
  cmd->add_option("--out", opt->out, "Output folder (written atomically)")->required();
  cmd->add_option("--sequences", opt->synth.sequences, "Number of sequences (songs)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--dancers", opt->synth.dancer_counts, "Dancer counts, used in turn")
      ->delimiter(',')
      ->check(CLI::Range(1, 10))
      ->capture_default_str();
  cmd->add_option("--seconds", opt->synth.seconds, "Length of every sequence")->check(CLI::Range(5.0, 600.0))->capture_default_str();
  cmd->add_option("--seed", opt->synth.seed, "Random seed: the same seed writes the same files")->capture_default_str();
  cmd->add_option("--sample-rate", opt->synth.sample_rate, "Music sample rate (Hz)")
      ->check(CLI::Range(8000, 192000))
      ->capture_default_str();
  cmd->add_option("--min-distance", opt->synth.min_distance, "Minimum distance between two dancers' roots (m)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->callback([opt, &global] {
    opt->synth.threads = torch::get_num_threads();
    ProgressBar bar("synth", static_cast<size_t>(opt->synth.sequences), global.quiet);
    opt->synth.progress = [&bar](size_t done, size_t) { bar.update(done); };
    synth::write_synth_dataset(opt->out, opt->synth);
    bar.finish();
    spdlog::info("{}: {} sequences of {} s", opt->out, opt->synth.sequences, opt->synth.seconds);
  });
}

}  // namespace troupe::cli
