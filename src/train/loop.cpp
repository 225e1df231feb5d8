#include "train/loop.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>

#include "core/atomic_file.h"
#include "core/error.h"

namespace troupe::train {
namespace {

namespace fs = std::filesystem;

const char* kLogFile = "train_log.jsonl";
const char* kConfigFile = "config.json";

// SplitMix64's finalizer: nearby inputs give unrelated outputs.
uint64_t mix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// The stream of step `step` (-1: validation, the same every time so curves are comparable).
uint64_t step_seed(uint64_t seed, int64_t step) { return mix(seed ^ mix(static_cast<uint64_t>(step + 1))); }

void seed_everything(uint64_t seed, int64_t step, std::mt19937_64& rng) {
  const uint64_t s = step_seed(seed, step);
  torch::manual_seed(s);
  rng.seed(mix(s));
}

// The state the loop itself keeps in a checkpoint, next to the trainee's.
struct RunState {
  int64_t step = 0;
  uint64_t seed = 0;
  double seconds = 0;  // training time so far, across resumes
};

void save_run(const Trainee& trainee, const std::string& path, const RunState& state) {
  model::save_checkpoint(path, trainee.checkpoint_format(), [&](torch::serialize::OutputArchive& archive) {
    model::write_int(archive, "run.step", state.step);
    model::write_int(archive, "run.seed", static_cast<int64_t>(state.seed));
    archive.write("run.seconds", torch::tensor(state.seconds, torch::kFloat64));
    trainee.save(archive);
  });
}

RunState resume_run(Trainee& trainee, const std::string& path) {
  if (!fs::exists(path)) fail_file(path, "--resume: there is no checkpoint to resume (start without --resume)");
  return model::load_checkpoint(path, trainee.checkpoint_format(), [&](torch::serialize::InputArchive& archive) {
    RunState state;
    state.step = model::read_int(archive, "run.step");
    state.seed = static_cast<uint64_t>(model::read_int(archive, "run.seed"));
    torch::Tensor seconds;
    archive.read("run.seconds", seconds);
    state.seconds = seconds.item<double>();
    trainee.load(archive);
    return state;
  });
}

void prepare_out_dir(const LoopOptions& options, const World& world) {
  if (!world.writes()) return;
  std::error_code error;
  fs::create_directories(options.out_dir, error);
  if (error) fail_file(options.out_dir, "cannot create the output folder (" + error.message() + ")");
  const std::string checkpoint = checkpoint_path(options.out_dir);
  if (!options.resume && fs::exists(checkpoint))
    fail_file(checkpoint, "a run is already here: pass --resume to continue it, or choose another --out");
}

void write_config(const Trainee& trainee, const LoopOptions& options, uint64_t seed) {
  nlohmann::json j;
  j["format"] = trainee.checkpoint_format().name;
  j["loop"] = {{"steps", options.steps},
               {"log_every", options.log_every},
               {"checkpoint_every", options.checkpoint_every},
               {"validate_every", options.validate_every},
               {"seed", seed}};
  j["trainer"] = trainee.describe();
  write_file_atomically((fs::path(options.out_dir) / kConfigFile).string(),
                        [&](std::ostream& out) { out << j.dump(2) << "\n"; });
}

// Starts the log afresh, or (on resume) drops the lines written after the checkpoint, which the
// resumed run is about to redo.
void reset_log(const std::string& path, int64_t resumed_step) {
  std::vector<std::string> kept;
  if (resumed_step > 0) {
    std::ifstream in(path);
    for (std::string line; std::getline(in, line);) {
      const auto j = nlohmann::json::parse(line, nullptr, false);
      if (!j.is_discarded() && j.value("step", int64_t{0}) <= resumed_step) kept.push_back(line);
    }
  }
  write_file_atomically(path, [&](std::ostream& out) {
    for (const auto& line : kept) out << line << "\n";
  });
}

void append_log(std::ofstream& log, nlohmann::json line, const LossTerms& terms) {
  for (const auto& [name, value] : terms) line[name] = value;
  log << line.dump() << "\n";
  log.flush();
}

bool every(int64_t done, int64_t interval) { return interval > 0 && done % interval == 0; }

// Each term's mean over the processes.
LossTerms averaged(const LossTerms& terms, const World& world) {
  if (world.size() == 1) return terms;
  std::vector<double> values;
  for (const auto& term : terms) values.push_back(term.second);
  auto tensor = torch::tensor(values, torch::kFloat64);
  world.average(tensor);
  LossTerms out = terms;
  for (size_t i = 0; i < out.size(); ++i) out[i].second = tensor[static_cast<int64_t>(i)].item<double>();
  return out;
}

// Rank 0's weights in every process, so that all start from one model whatever each built.
void share_weights(Trainee& trainee, const World& world) {
  if (world.size() == 1) return;
  world.broadcast(trainee.parameters());
}

}  // namespace

std::string checkpoint_path(const std::string& out_dir) { return (fs::path(out_dir) / "checkpoint.pt").string(); }

LoopResult run_training(Trainee& trainee, const LoopOptions& options) {
  const World one_process;
  const World& world = options.world != nullptr ? *options.world : one_process;
  prepare_out_dir(options, world);
  const std::string checkpoint = checkpoint_path(options.out_dir);
  RunState state{0, options.seed, 0};
  if (options.resume) state = resume_run(trainee, checkpoint);
  share_weights(trainee, world);
  GradientSync gradients(world, trainee.parameters());
  const std::string log_path = (fs::path(options.out_dir) / kLogFile).string();
  std::ofstream log;
  if (world.writes()) {
    write_config(trainee, options, state.seed);
    reset_log(log_path, state.step);
    log.open(log_path, std::ios::app);
  }

  LoopResult result;
  result.first_step = state.step;
  std::mt19937_64 rng;
  std::vector<LossTerms> interval_terms;
  double interval_seconds = 0, call_seconds = 0;
  const auto validate = [&](int64_t done) {
    seed_everything(state.seed, -1, rng);
    result.last_validation = trainee.validate();
    if (world.writes() && !result.last_validation.empty())
      append_log(log, {{"step", done}, {"split", "val"}, {"seconds", state.seconds}}, result.last_validation);
  };

  for (int64_t step = state.step; step < options.steps; ++step) {
    seed_everything(state.seed, step, rng);
    const auto start = std::chrono::steady_clock::now();
    result.last_train = averaged(trainee.train_step({step, rng, world, gradients}), world);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    state.seconds += seconds;
    interval_seconds += seconds;
    call_seconds += seconds;
    interval_terms.push_back(result.last_train);
    const int64_t done = step + 1;
    const bool last = done == options.steps;

    if (every(done, options.log_every) || last) {
      const double per_step = interval_seconds / static_cast<double>(interval_terms.size());
      if (world.writes())
        append_log(log,
                   {{"step", done}, {"split", "train"}, {"lr", trainee.learning_rate(step)}, {"seconds", state.seconds},
                    {"step_seconds", per_step}},
                   mean_terms(interval_terms));
      interval_terms.clear();
      interval_seconds = 0;
    }
    if (every(done, options.validate_every) || (last && options.validate_every > 0)) validate(done);
    state.step = done;
    if (world.writes() && (every(done, options.checkpoint_every) || last)) save_run(trainee, checkpoint, state);
    if (world.writes() && options.progress) options.progress(done, options.steps, result.last_train);
  }
  result.steps = std::max(options.steps, result.first_step);
  const int64_t ran = result.steps - result.first_step;
  if (ran > 0) result.seconds_per_step = call_seconds / static_cast<double>(ran);
  return result;
}

model::TrainingData training_data_of(const data::DatasetCache& cache) {
  const auto& m = cache.manifest();
  return {cache.normalizer(), m.options.features, m.options.window, m.options.pad_to, m.fingerprint};
}

WindowSampler::WindowSampler(const data::DatasetCache& cache, const std::string& split,
                             const std::vector<int64_t>& counts) {
  for (const int64_t c : counts) {
    auto windows = cache.windows_with_dancers(split, c);
    if (windows.empty()) continue;
    total_ += static_cast<int64_t>(windows.size());
    counts_.push_back(c);
    windows_.push_back(std::move(windows));
  }
  if (counts_.empty()) throw Error("dataset cache split '" + split + "': no training windows with the dancer counts asked for");
}

std::vector<int64_t> WindowSampler::draw(std::mt19937_64& rng, int64_t batch) const {
  int64_t pick = std::uniform_int_distribution<int64_t>(0, total_ - 1)(rng);
  size_t group = 0;
  while (pick >= static_cast<int64_t>(windows_[group].size())) pick -= static_cast<int64_t>(windows_[group++].size());
  const auto& windows = windows_[group];
  std::uniform_int_distribution<size_t> any(0, windows.size() - 1);
  std::vector<int64_t> out(static_cast<size_t>(batch));
  for (auto& w : out) w = windows[any(rng)];
  return out;
}

std::string training_split(const data::DatasetCache& cache) { return cache.has_split("train") ? "train" : "all"; }

std::vector<int64_t> trainable_counts(const data::DatasetCache& cache, const std::string& split, int64_t max_dancers,
                                      const std::vector<int64_t>& only) {
  std::vector<int64_t> kept;
  for (const int64_t c : cache.dancer_counts(split)) {
    if (!only.empty() && std::find(only.begin(), only.end(), c) == only.end()) continue;
    if (c > max_dancers) {
      spdlog::warn("skipping {}-dancer windows: the model serves at most {} dancers", c, max_dancers);
      continue;
    }
    kept.push_back(c);
  }
  if (kept.empty()) throw Error("dataset cache split '" + split + "': no windows with a dancer count this model can train on");
  return kept;
}

std::vector<std::vector<int64_t>> validation_batches(const data::DatasetCache& cache, const std::vector<int64_t>& counts,
                                                     int64_t max_windows, int64_t batch) {
  std::vector<std::vector<int64_t>> batches;
  if (!cache.has_split("val")) return batches;
  std::map<int64_t, std::vector<int64_t>> by_count;
  int64_t total = 0;
  for (const int64_t c : counts) total += static_cast<int64_t>((by_count[c] = cache.windows_with_dancers("val", c)).size());
  const double stride = std::max(1.0, static_cast<double>(total) / static_cast<double>(max_windows));
  for (const auto& [count, windows] : by_count) {
    std::vector<int64_t> current;
    for (double i = 0; i < static_cast<double>(windows.size()); i += stride) {
      current.push_back(windows[static_cast<size_t>(i)]);
      if (static_cast<int64_t>(current.size()) == batch) batches.push_back(std::exchange(current, {}));
    }
    if (!current.empty()) batches.push_back(current);
  }
  return batches;
}

nlohmann::json cache_json(const data::DatasetCache& cache) {
  const auto manifest = nlohmann::json::parse(data::manifest_json(cache.manifest()));
  return {{"options", manifest.at("options")}, {"source", manifest.at("source")}};
}

nlohmann::json run_description(const std::string& model, const nlohmann::json& config, const data::DatasetCache& cache,
                               const std::string& split, const WindowSampler& sampler, size_t validation_batches,
                               const nlohmann::json& options) {
  return {{"model", model},
          {"config", config},
          {"data", cache_json(cache)},
          {"split", split},
          {"dancer_counts", sampler.counts()},
          {"validation_batches", validation_batches},
          {"options", options}};
}

void copy_weights(const torch::nn::Module& from, torch::nn::Module& to) {
  torch::NoGradGuard no_grad;
  const auto copy_all = [](const std::vector<torch::Tensor>& source, std::vector<torch::Tensor> target) {
    TORCH_CHECK(source.size() == target.size(), "copy_weights: different architectures");
    for (size_t i = 0; i < source.size(); ++i) target[i].copy_(source[i]);
  };
  copy_all(from.parameters(), to.parameters());
  copy_all(from.buffers(), to.buffers());
}

void clip_gradients(const std::vector<torch::Tensor>& parameters, double max_norm) {
  if (max_norm > 0) torch::nn::utils::clip_grad_norm_(parameters, max_norm);
}

LossTerms mean_terms(const std::vector<LossTerms>& terms) {
  if (terms.empty()) return {};
  LossTerms mean = terms.front();
  for (auto& [name, value] : mean) value = 0;
  for (const auto& t : terms)
    for (size_t i = 0; i < mean.size() && i < t.size(); ++i) mean[i].second += t[i].second;
  for (auto& [name, value] : mean) value /= static_cast<double>(terms.size());
  return mean;
}

}  // namespace troupe::train
