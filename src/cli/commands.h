#pragma once
// Each subcommand lives in commands/<name>.cpp and registers itself on the app through one of
// these functions; main.cpp lists them in the order `troupe --help` shows them.
#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace troupe::cli {

// Options every subcommand sees.
struct GlobalOptions {
  bool quiet = false;
  std::vector<std::string> arguments;  // argv[1..] as given (train --nproc starts workers with them)
};

// --device cpu|cuda|cuda:N on `cmd`; commands check it with model::parse_device before any work.
void add_device_option(CLI::App& cmd, std::string& device);

void add_demo_command(CLI::App& app, const GlobalOptions& global);
void add_generate_command(CLI::App& app, const GlobalOptions& global);
void add_trajectories_command(CLI::App& app, const GlobalOptions& global);
void add_edit_command(CLI::App& app, const GlobalOptions& global);
void add_synth_command(CLI::App& app, const GlobalOptions& global);
void add_data_command(CLI::App& app, const GlobalOptions& global);
void add_train_command(CLI::App& app, const GlobalOptions& global);
void add_eval_command(CLI::App& app, const GlobalOptions& global);
void add_export_command(CLI::App& app, const GlobalOptions& global);
void add_view_command(CLI::App& app, const GlobalOptions& global);
void add_features_command(CLI::App& app, const GlobalOptions& global);
void add_beats_command(CLI::App& app, const GlobalOptions& global);
void add_model_command(CLI::App& app, const GlobalOptions& global);
void add_inspect_command(CLI::App& app, const GlobalOptions& global);
void add_skeleton_command(CLI::App& app, const GlobalOptions& global);

}  // namespace troupe::cli
