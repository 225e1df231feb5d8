// `troupe train dbn|motion --data CACHE --config tiny|small|paper --out DIR [...]`: train the
// Dance-Beat Navigator or the denoiser on a prepared cache (docs/training.md). Both write
// OUT/checkpoint.pt, OUT/train_log.jsonl and OUT/config.json, and continue with --resume.
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/progress.h"
#include "generate/models.h"
#include "model/tcdiff/checkpoint.h"
#include "core/error.h"
#include "model/common/device.h"
#include "train/dbn_trainer.h"
#include "train/launcher.h"
#include "train/motion_trainer.h"

namespace troupe::cli {

namespace {

// Options both subcommands take. 0 means "the trainer's default" for batch, lr and val_every.
struct CommonOptions {
  std::string data, config, out;
  int64_t steps = 1000, batch = 0, log_every = 50, checkpoint_every = 500, val_every = 0;
  double lr = 0, clip_grad = 0;
  uint64_t seed = 42;
  bool resume = false;
  int nproc = 1;
  std::string backend;  // default: by device
  int timeout = 60;
  std::string device = "cpu";
};

void add_common_options(CLI::App& cmd, CommonOptions& o) {
  cmd.add_option("--data", o.data, "Dataset cache from `troupe data prepare`")->required();
  cmd.add_option("--config", o.config, "Model preset")->required()->check(CLI::IsMember({"tiny", "small", "paper"}));
  cmd.add_option("--out", o.out, "Run folder: checkpoint.pt, train_log.jsonl, config.json")->required();
  cmd.add_option("--steps", o.steps, "Total optimizer steps (a resumed run counts its earlier steps)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd.add_option("--batch", o.batch, "Windows per step (default: 64 for dbn, 16 for motion)")->check(CLI::PositiveNumber);
  cmd.add_option("--lr", o.lr, "Learning rate (default: per model and preset, see docs/training.md)")
      ->check(CLI::PositiveNumber);
  cmd.add_option("--seed", o.seed, "Seed of the initial weights and every step's sampling (kept on --resume)")
      ->capture_default_str();
  cmd.add_flag("--resume", o.resume, "Continue the run in --out from its checkpoint");
  cmd.add_option("--log-every", o.log_every, "Steps per train_log.jsonl line")->check(CLI::PositiveNumber)->capture_default_str();
  cmd.add_option("--checkpoint-every", o.checkpoint_every, "Steps between checkpoints (one is always written at the end)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd.add_option("--val-every", o.val_every, "Steps between validations on 'val' (default: --checkpoint-every)")
      ->check(CLI::PositiveNumber);
  cmd.add_option("--clip-grad", o.clip_grad, "Clip the gradient norm to this (default: off)")->check(CLI::PositiveNumber);
  cmd.add_option("--nproc", o.nproc,
                 "Data-parallel worker processes on this machine (several machines: torchrun's RANK, WORLD_SIZE, "
                 "MASTER_ADDR, MASTER_PORT in the environment instead; docs/training.md)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd.add_option("--backend", o.backend, "c10d backend between processes (default: gloo on cpu, nccl on cuda)")
      ->check(CLI::IsMember({"gloo", "nccl"}));
  add_device_option(cmd, o.device);
  cmd.add_option("--timeout", o.timeout, "Seconds a process waits for the others before the run fails")
      ->check(CLI::Range(1, 86400))
      ->capture_default_str();
}

// argv without --nproc and its value: what each worker runs.
std::vector<std::string> worker_arguments(const std::vector<std::string>& arguments) {
  std::vector<std::string> kept;
  for (size_t i = 0; i < arguments.size(); ++i) {
    if (arguments[i] == "--nproc") {
      ++i;
      continue;
    }
    if (arguments[i].rfind("--nproc=", 0) == 0) continue;
    kept.push_back(arguments[i]);
  }
  return kept;
}

// With --nproc N (and not already a worker): starts the workers and returns true when they end.
bool launched_workers(const CommonOptions& o, const GlobalOptions& global) {
  if (o.nproc == 1) return false;
  if (std::getenv("WORLD_SIZE") != nullptr)
    throw Error("--nproc: WORLD_SIZE is already set (torchrun or a launcher started this process): leave --nproc out");
  if (!train::distributed_available())
    throw Error("--nproc: this build of Troupe has no c10d Gloo (libgloo-dev): it trains in one process only");
  spdlog::info("starting {} worker processes", o.nproc);
  const auto result = train::run_local_workers(o.nproc, worker_arguments(global.arguments));
  if (!result.ok) throw Error("training stopped: " + result.problem);
  return true;
}

train::WorldConfig world_config(const CommonOptions& o, const torch::Device& device) {
  auto config = train::WorldConfig::from_environment();
  config.backend = !o.backend.empty() ? o.backend : device.is_cuda() ? "nccl" : "gloo";
  config.timeout = std::chrono::seconds(o.timeout);
  return config;
}

// The process's device: --device, with plain cuda meaning the local rank's GPU.
torch::Device training_device(const CommonOptions& o) {
  return model::worker_device(model::parse_device(o.device), train::WorldConfig::from_environment().local_rank);
}

std::string format_terms(const train::LossTerms& terms) {
  std::string note;
  for (const auto& [name, value] : terms) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%s%s %.4g", note.empty() ? "" : " ", name.c_str(), value);
    note += buffer;
  }
  return note;
}

void run(train::Trainee& trainee, const CommonOptions& o, const train::World& world, bool quiet) {
  train::LoopOptions loop;
  loop.world = &world;
  loop.out_dir = o.out;
  loop.steps = o.steps;
  loop.log_every = o.log_every;
  loop.checkpoint_every = o.checkpoint_every;
  loop.validate_every = o.val_every > 0 ? o.val_every : o.checkpoint_every;
  loop.seed = o.seed;
  loop.resume = o.resume;
  ProgressBar bar("training", static_cast<size_t>(o.steps), quiet || !world.writes());
  loop.progress = [&bar](int64_t done, int64_t, const train::LossTerms& terms) {
    bar.update(static_cast<size_t>(done), format_terms(terms));
  };
  const train::LoopResult result = train::run_training(trainee, loop);
  bar.finish();
  if (!world.writes()) return;
  spdlog::info("{}: steps {} to {} at {:.1f} ms/step", train::checkpoint_path(o.out), result.first_step, result.steps,
               1e3 * result.seconds_per_step);
  if (!result.last_validation.empty()) spdlog::info("validation: {}", format_terms(result.last_validation));
}

// The paper's Table 3 variants: the full model, or one part taken out.
void apply_ablation(tcdiff::TcdiffConfig& config, const std::string& variant) {
  config.use_footwork_adaptor = variant != "no-footwork-adaptor";
  config.use_fusion_projection = variant != "no-fusion-projection";
  config.one_stage_baseline = variant == "one-stage";
}

// Paper fusion is built for one count: the one with the most training windows unless asked.
int64_t most_common_count(const data::DatasetCache& cache) {
  const std::string split = train::training_split(cache);
  int64_t best = 0;
  size_t most = 0;
  for (const int64_t c : cache.dancer_counts(split)) {
    const size_t windows = cache.windows_with_dancers(split, c).size();
    if (windows > most) std::tie(best, most) = std::make_pair(c, windows);
  }
  return best;
}

// --init: a model directory's denoiser or a motion run's EMA weights.
tcdiff::TrainedMotion initial_motion_weights(const std::string& path) {
  if (std::filesystem::is_directory(path)) return generate::load_models(path).motion;
  return train::load_trained_motion(path);
}

void add_dbn(CLI::App& train_cmd, const GlobalOptions& global) {
  auto* cmd = train_cmd.add_subcommand("dbn", "Train the Dance-Beat Navigator (music -> floor trajectories)");
  struct Options : CommonOptions {
    double lr_milestone = 0.5;
    double input_noise = 0;
    std::optional<double> lambda_distcon;
  };
  auto opt = std::make_shared<Options>();  // outlives this function: CLI11 writes into it at parse time
  add_common_options(*cmd, *opt);
  cmd->add_option("--lr-milestone", opt->lr_milestone, "Fraction of --steps after which the LR drops to x0.05")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--input-noise", opt->input_noise,
                  "Std of noise on the input trajectories (normalized units), for a sturdier roll-out")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--lambda-distcon", opt->lambda_distcon,
                  "Weight of the Distance-Consistency loss (default: the preset's, 2; 0 trains without it)")
      ->check(CLI::NonNegativeNumber);
  cmd->callback([opt, &global] {
    const torch::Device device = training_device(*opt);
    if (launched_workers(*opt, global)) return;
    const train::World world(world_config(*opt, device));
    const auto cache = data::DatasetCache::open(opt->data);
    auto config = dbn::DbnConfig::preset(opt->config);
    if (opt->lambda_distcon) config.lambda_distcon = *opt->lambda_distcon;
    train::DbnTrainOptions options;
    if (opt->batch > 0) options.batch = opt->batch;
    if (opt->lr > 0) options.lr = opt->lr;
    options.total_steps = opt->steps;
    options.lr_milestone = opt->lr_milestone;
    options.clip_grad_norm = opt->clip_grad;
    options.input_noise = opt->input_noise;
    options.device = device;
    torch::manual_seed(opt->seed);  // the initial weights
    train::DbnTrainer trainer(cache, config, options);
    run(trainer, *opt, world, global.quiet);
  });
}

void add_motion(CLI::App& train_cmd, const GlobalOptions& global) {
  auto* cmd = train_cmd.add_subcommand("motion", "Train the trajectory-controllable denoiser (trajectories -> motion)");
  struct Options : CommonOptions {
    std::string fusion = "paper";
    std::string ablation = "full";
    int64_t dancers = 0;
    double ema_beta = 0;
    double lr_final = 1.0;
    std::string init;
  };
  auto opt = std::make_shared<Options>();
  add_common_options(*cmd, *opt);
  cmd->add_option("--fusion", opt->fusion, "paper (one dancer count) or count-agnostic (any count)")
      ->check(CLI::IsMember({"paper", "count-agnostic"}))
      ->capture_default_str();
  cmd->add_option("--ablation", opt->ablation,
                  "Table 3 variant: full, no-footwork-adaptor, no-fusion-projection, or one-stage (EDGE-style: "
                  "the denoiser writes the floor path too)")
      ->check(CLI::IsMember({"full", "no-footwork-adaptor", "no-fusion-projection", "one-stage"}))
      ->capture_default_str();
  cmd->add_option("--dancers", opt->dancers, "Train on this dancer count only (paper fusion default: the most common)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--ema-beta", opt->ema_beta, "EMA decay (default: 0.9999 paper, 0.999 tiny/small)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--lr-final", opt->lr_final,
                  "Cosine annealing: the learning rate falls to this fraction of --lr by --steps (1: constant)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--init", opt->init,
                  "Fine-tune: start from these weights, a model directory or a motion run's checkpoint.pt (same "
                  "--config and --fusion; they keep their own normalizer)")
      ->check(CLI::ExistingPath);
  cmd->callback([opt, &global] {
    const torch::Device device = training_device(*opt);
    if (launched_workers(*opt, global)) return;
    const train::World world(world_config(*opt, device));
    const auto cache = data::DatasetCache::open(opt->data);
    auto config = tcdiff::tcdiff_preset(opt->config);
    config.fusion = tcdiff::parse_fusion_mode(opt->fusion);
    apply_ablation(config, opt->ablation);
    auto options = train::motion_train_defaults(opt->config);
    if (opt->batch > 0) options.batch = opt->batch;
    if (opt->lr > 0) options.lr = opt->lr;
    if (opt->ema_beta > 0) options.ema_beta = opt->ema_beta;
    options.lr_final = opt->lr_final;
    options.total_steps = opt->steps;
    options.init = opt->init;
    options.clip_grad_norm = opt->clip_grad;
    if (opt->dancers > 0) options.dancers = {opt->dancers};
    options.device = device;
    if (config.fusion == tcdiff::FusionMode::kPaper)
      config.dancers = opt->dancers > 0 ? opt->dancers : most_common_count(cache);
    torch::manual_seed(opt->seed);  // the initial weights
    train::MotionTrainer trainer(cache, config, options);
    if (!opt->init.empty()) trainer.start_from(initial_motion_weights(opt->init));
    run(trainer, *opt, world, global.quiet);
  });
}

}  // namespace

void add_train_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand("train", "Train the DBN (dbn) or the motion denoiser (motion) on a prepared cache");
  cmd->require_subcommand(1);
  add_dbn(*cmd, global);
  add_motion(*cmd, global);
}

}  // namespace troupe::cli
