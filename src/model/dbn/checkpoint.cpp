#include "model/dbn/checkpoint.h"

#include "core/error.h"

namespace troupe::dbn {
namespace {

const std::string kConfigPrefix = "dbn.config.";
const std::string kWeights = "dbn.weights";

}  // namespace

void save_dbn(torch::serialize::OutputArchive& archive, const DanceBeatNavigator& model) {
  model::write_config(archive, kConfigPrefix, model->config());
  model::write_weights(archive, kWeights, *model);
}

DanceBeatNavigator load_dbn(torch::serialize::InputArchive& archive) {
  try {
    const auto config = model::read_config<DbnConfig>(archive, kConfigPrefix);
    config.validate();
    model::check_weights_present(config.min_weight_count(), model::stored_weight_count(archive, kWeights),
                                 "DBN checkpoint");
    DanceBeatNavigator model(config);
    model::read_weights(archive, kWeights, *model, "DBN checkpoint");
    return model;
  } catch (const c10::Error& e) {
    throw Error(std::string("DBN checkpoint: ") + e.what_without_backtrace());
  }
}

void save_dbn(const std::string& path, const DanceBeatNavigator& model) {
  model::save_checkpoint(path, kDbnCheckpointFormat, [&](auto& archive) { save_dbn(archive, model); });
}

DanceBeatNavigator load_dbn(const std::string& path) {
  return model::load_checkpoint(path, kDbnCheckpointFormat, [](auto& archive) { return load_dbn(archive); });
}

}  // namespace troupe::dbn
