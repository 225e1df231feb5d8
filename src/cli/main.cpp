// build/troupe: the command-line front door. Parses global options, sets up logging and
// libtorch's threads, then runs one subcommand. Every user error ends as one line on stderr
// and a non-zero exit code.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <cstdlib>
#include <iostream>
#include <new>
#include <thread>

#include "cli/commands.h"
#include "core/error.h"
#include "core/input.h"

namespace {

void configure_logging(bool quiet) {
  auto logger = spdlog::stderr_color_mt("troupe");
  logger->set_pattern("%^[%l]%$ %v");
  logger->set_level(quiet ? spdlog::level::warn : spdlog::level::info);
  spdlog::set_default_logger(logger);
}

// libtorch starts with one intra-op thread here; use what the user asked for (default: all cores,
// shared out among the local workers of a data-parallel run).
void configure_threads(int threads) {
  int n = threads;
  if (n == 0) {
    const char* workers = std::getenv("LOCAL_WORLD_SIZE");
    const int sharing = workers != nullptr ? std::max(1, std::atoi(workers)) : 1;
    n = std::max(1, static_cast<int>(std::max(1u, std::thread::hardware_concurrency())) / sharing);
  }
  torch::set_num_threads(n);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Troupe: music to group dance (TCDiff in C++)", "troupe"};
  app.set_version_flag("--version", std::string("troupe ") + TROUPE_VERSION);
  app.fallthrough();  // global options may follow the subcommand

  troupe::cli::GlobalOptions global;
  global.arguments.assign(argv + 1, argv + argc);
  int threads = 0;
  app.add_flag("-q,--quiet", global.quiet, "Only print warnings and errors");
  app.add_option("--threads", threads, "Compute threads (default: all cores)")->check(CLI::NonNegativeNumber);

  // In the order `troupe --help` lists them: the product first, then data and training, then tools.
  troupe::cli::add_demo_command(app, global);
  troupe::cli::add_generate_command(app, global);
  troupe::cli::add_edit_command(app, global);
  troupe::cli::add_trajectories_command(app, global);
  troupe::cli::add_synth_command(app, global);
  troupe::cli::add_data_command(app, global);
  troupe::cli::add_train_command(app, global);
  troupe::cli::add_eval_command(app, global);
  troupe::cli::add_export_command(app, global);
  troupe::cli::add_view_command(app, global);
  troupe::cli::add_features_command(app, global);
  troupe::cli::add_beats_command(app, global);
  troupe::cli::add_model_command(app, global);
  troupe::cli::add_inspect_command(app, global);
  troupe::cli::add_skeleton_command(app, global);

  app.parse_complete_callback([&] {
    configure_logging(global.quiet);
    configure_threads(threads);
  });

  try {
    app.parse(argc, argv);
    if (app.get_subcommands().empty()) {  // bare `troupe`: show what there is to do
      std::cerr << app.help();
      return 1;
    }
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::cerr << "troupe: error: " << e.what() << " (see troupe --help)\n";
    return 2;
  } catch (const troupe::Error& e) {
    std::cerr << "troupe: error: " << e.what() << "\n";
    return 1;
  } catch (const std::bad_alloc&) {  // not a bug: the readers turn it into an Error naming the input where they can
    std::cerr << "troupe: error: out of memory\n";
    return 1;
  } catch (const std::exception& e) {  // a bug; a library's message can run to pages, or repeat input
    std::cerr << "troupe: internal error: " << troupe::clip(e.what(), 300) << "\n";
    return 2;
  }
  return 0;
}
