// `troupe model info`: what a model configuration costs — parameters per part of the paper's
// architecture and FLOPs per forward pass. `troupe model pack`: a model directory for
// generation from two training runs.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "core/error.h"
#include "core/input.h"
#include "generate/models.h"
#include "train/dbn_trainer.h"
#include "train/motion_trainer.h"
#include "model/tcdiff/denoiser.h"
#include "model/tcdiff/flops.h"

namespace troupe::cli {

namespace {

constexpr size_t kMaxCardBytes = size_t{1} << 20;  // a card is a few kilobytes of JSON

struct ModelInfoOptions {
  std::string config = "paper";
  std::string fusion = "paper";
  int64_t dancers = 5;
  int64_t window = 0;
  int64_t music_dim = 0;
  bool json = false;
};

tcdiff::TcdiffConfig denoiser_config(const ModelInfoOptions& o) {
  auto c = tcdiff::tcdiff_preset(o.config);
  c.dancers = o.dancers;
  c.fusion = o.fusion == "paper" ? tcdiff::FusionMode::kPaper : tcdiff::FusionMode::kCountAgnostic;
  if (o.window > 0) c.window = o.window;
  if (o.music_dim > 0) c.music_dim = o.music_dim;
  return c;
}

nlohmann::json denoiser_info(const tcdiff::TcdiffConfig& config, int64_t dancers) {
  const tcdiff::Denoiser model(config);
  nlohmann::json parameters;
  int64_t total = 0;
  for (const auto& p : model->parameters()) total += p.numel();
  for (const auto& [part, n] : model->parameter_counts()) parameters[part] = n;
  parameters["total"] = total;
  return {{"window", config.window},
          {"dancers", dancers},
          {"latent_dim", config.latent_dim},
          {"layers", config.layers},
          {"music_dim", config.music_dim},
          {"parameters", parameters},
          {"forward_flops", tcdiff::denoiser_forward_flops(config, dancers)}};
}

void print_table(const nlohmann::json& info) {
  std::printf("TCDiff denoiser: %lld dancers x %lld frames, d %lld, %lld layers, music %lld-d\n",
              info["dancers"].get<long long>(), info["window"].get<long long>(), info["latent_dim"].get<long long>(),
              info["layers"].get<long long>(), info["music_dim"].get<long long>());
  std::printf("  %-42s %14s\n", "parameters", "count");
  for (const auto& [part, n] : info["parameters"].items())
    std::printf("  %-42s %14lld\n", part.c_str(), n.get<long long>());
  std::printf("  %-42s %14s\n", "forward FLOPs (one guidance branch)", "GFLOP");
  for (const auto& [part, n] : info["forward_flops"].items())
    std::printf("  %-42s %14.3f\n", part.c_str(), n.get<double>() / 1e9);
}

void add_pack(CLI::App& model) {
  auto* pack = model.add_subcommand("pack", "Make a model directory (for generate --model) from two training runs");
  struct Options {
    std::string dbn, motion, out, id, card;
  };
  auto opt = std::make_shared<Options>();
  pack->add_option("--dbn", opt->dbn, "checkpoint.pt of a `troupe train dbn` run")->required();
  pack->add_option("--motion", opt->motion, "checkpoint.pt of a `troupe train motion` run")->required();
  pack->add_option("--out", opt->out, "Model directory to write")->required();
  pack->add_option("--id", opt->id, "Model id, reported by every generation")->required();
  pack->add_option("--card", opt->card, "JSON model card to embed (data, config, steps, wall time, metrics)");
  pack->callback([opt] {
    nlohmann::json card = nlohmann::json::object();
    if (!opt->card.empty()) {
      const std::string text = read_text_file(opt->card, kMaxCardBytes, "a model card (JSON)");
      try {
        card = nlohmann::json::parse(text);
      } catch (const nlohmann::json::exception& e) {
        fail_file(opt->card, "not JSON: " + clip(e.what()));
      }
    }
    generate::pack_models(train::load_trained_dbn(opt->dbn), train::load_trained_motion(opt->motion), opt->out, opt->id,
                          card);
    std::cout << opt->out << ": model " << opt->id << "\n";
  });
}

void add_convert(CLI::App& model) {
  auto* convert = model.add_subcommand(
      "convert", "Rewrite a model directory in the current format (version 1's libtorch files as .npz)");
  struct Options {
    std::string in, out;
  };
  auto opt = std::make_shared<Options>();
  convert->add_option("model", opt->in, "Model directory to read")->required();
  convert->add_option("--out", opt->out, "Model directory to write (default: the same one)");
  convert->callback([opt] {
    const std::string out = opt->out.empty() ? opt->in : opt->out;
    generate::convert_models(opt->in, out);
    std::cout << out << ": model format version " << generate::kModelVersion << "\n";
  });
}

}  // namespace

void add_model_command(CLI::App& app, const GlobalOptions&) {
  auto* model = app.add_subcommand("model", "Inspect model configurations; pack trained runs for generation; convert model directories");
  model->require_subcommand(1);
  auto* info = model->add_subcommand("info", "Parameter counts per module and FLOPs per forward pass");
  auto opt = std::make_shared<ModelInfoOptions>();
  info->add_option("--config", opt->config, "Preset: tiny, small or paper")->capture_default_str();
  info->add_option("--dancers", opt->dancers, "Dancers per sample (C)")->capture_default_str()->check(CLI::Range(1, 10));
  info->add_option("--fusion", opt->fusion, "Fusion Projection: paper (fixed C) or agnostic (any C)")
      ->capture_default_str()
      ->check(CLI::IsMember({"paper", "agnostic"}));
  info->add_option("--window", opt->window, "Frames per sample (default: the preset's)");
  info->add_option("--music-dim", opt->music_dim, "Music feature width (35 paper, 876 official 438-d packed)");
  info->add_flag("--json", opt->json, "Print JSON");
  info->callback([opt] {
    const auto result = denoiser_info(denoiser_config(*opt), opt->dancers);
    if (opt->json)
      std::cout << nlohmann::json{{"denoiser", result}}.dump(2) << "\n";
    else
      print_table(result);
  });
  add_pack(*model);
  add_convert(*model);
}

}  // namespace troupe::cli
