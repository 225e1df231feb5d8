#include "model/dbn/checkpoint.h"

#include <map>
#include <type_traits>

#include "core/atomic_file.h"
#include "core/error.h"

namespace troupe::dbn {
namespace {

const std::string kConfigPrefix = "dbn.config.";
const std::string kWeights = "dbn.weights";

// Calls visit(name, field) for every numeric DbnConfig field, so saving and loading cannot
// drift apart. distcon_pairs is an enum and is stored as its integer value.
template <class Config, class Visit>
void visit_fields(Config& c, Visit&& visit) {
  visit("window", c.window);
  visit("step", c.step);
  visit("music_dim", c.music_dim);
  visit("max_dancers", c.max_dancers);
  visit("hidden", c.hidden);
  visit("lstm_layers", c.lstm_layers);
  visit("music_hidden", c.music_hidden);
  visit("blocks", c.blocks);
  visit("heads", c.heads);
  visit("mlp_ratio", c.mlp_ratio);
  visit("dropout", c.dropout);
  visit("lambda_velocity", c.lambda_velocity);
  visit("lambda_distcon", c.lambda_distcon);
  visit("savgol_window", c.savgol_window);
  visit("savgol_order", c.savgol_order);
  visit("learning_rate", c.learning_rate);
  visit("adam_beta1", c.adam_beta1);
  visit("adam_beta2", c.adam_beta2);
  visit("weight_decay", c.weight_decay);
}

std::map<std::string, std::vector<int64_t>> shapes(const DanceBeatNavigator& model) {
  std::map<std::string, std::vector<int64_t>> out;
  for (const auto& p : model->named_parameters()) out[p.key()] = p.value().sizes().vec();
  for (const auto& b : model->named_buffers()) out[b.key()] = b.value().sizes().vec();
  return out;
}

DbnConfig read_config(torch::serialize::InputArchive& archive) {
  DbnConfig c;
  visit_fields(c, [&](const char* name, auto& field) {
    torch::Tensor value;
    archive.read(kConfigPrefix + name, value);
    field = value.item<std::decay_t<decltype(field)>>();
  });
  torch::Tensor pairs;
  archive.read(kConfigPrefix + "distcon_pairs", pairs);
  c.distcon_pairs = static_cast<DistConPairs>(pairs.item<int64_t>());
  c.validate();
  return c;
}

}  // namespace

void save_dbn(torch::serialize::OutputArchive& archive, const DanceBeatNavigator& model) {
  auto c = model->config();
  visit_fields(c, [&](const char* name, auto& field) { archive.write(kConfigPrefix + name, torch::tensor(field)); });
  archive.write(kConfigPrefix + "distcon_pairs", torch::tensor(static_cast<int64_t>(c.distcon_pairs)));
  torch::serialize::OutputArchive weights;
  model->save(weights);
  archive.write(kWeights, weights);
}

DanceBeatNavigator load_dbn(torch::serialize::InputArchive& archive) {
  try {
    DanceBeatNavigator model(read_config(archive));
    const auto expected = shapes(model);
    torch::serialize::InputArchive weights;
    archive.read(kWeights, weights);
    model->load(weights);
    // Archive reads replace tensors wholesale, so a wrong-shaped weight would load silently.
    if (shapes(model) != expected) throw Error("DBN checkpoint: weights do not match the stored config");
    return model;
  } catch (const c10::Error& e) {
    throw Error(std::string("DBN checkpoint: ") + e.what_without_backtrace());
  }
}

void save_dbn(const std::string& path, const DanceBeatNavigator& model) {
  torch::serialize::OutputArchive archive;
  save_dbn(archive, model);
  write_path_atomically(path, [&](const std::string& tmp) { archive.save_to(tmp); });
}

DanceBeatNavigator load_dbn(const std::string& path) {
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path);
  } catch (const c10::Error&) {
    fail_file(path, "not a readable DBN checkpoint (missing, truncated or corrupt)");
  }
  try {
    return load_dbn(archive);
  } catch (const Error& e) {
    fail_file(path, e.what());
  }
}

}  // namespace troupe::dbn
