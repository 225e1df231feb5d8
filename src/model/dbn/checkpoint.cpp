#include "model/dbn/checkpoint.h"

#include "core/error.h"
#include "model/common/npz_archive.h"

namespace troupe::dbn {
namespace {

const std::string kConfigPrefix = "dbn.config.";
const std::string kWeights = "dbn.weights";

}  // namespace

template <class Archive>
void save_dbn(Archive& archive, const DanceBeatNavigator& model) {
  model::write_config(archive, kConfigPrefix, model->config());
  model::write_weights(archive, kWeights, *model);
}

template <class Archive>
DanceBeatNavigator load_dbn(Archive& archive) {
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

template void save_dbn(torch::serialize::OutputArchive&, const DanceBeatNavigator&);
template void save_dbn(model::NpzArchiveWriter&, const DanceBeatNavigator&);
template DanceBeatNavigator load_dbn(torch::serialize::InputArchive&);
template DanceBeatNavigator load_dbn(model::NpzArchiveReader&);

void save_dbn(const std::string& path, const DanceBeatNavigator& model) {
  model::save_checkpoint(path, kDbnCheckpointFormat, [&](torch::serialize::OutputArchive& archive) { save_dbn(archive, model); });
}

DanceBeatNavigator load_dbn(const std::string& path) {
  return model::load_checkpoint(path, kDbnCheckpointFormat, [](torch::serialize::InputArchive& archive) { return load_dbn(archive); });
}

}  // namespace troupe::dbn
