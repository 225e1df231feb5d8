#include "generate/model_files.h"

#include "generate/model_description.h"
#include "model/common/checkpoint.h"
#include "model/common/npz_archive.h"
#include "model/common/training_data.h"

namespace troupe::generate {
namespace {

model::CheckpointFormat dbn_format(int version) { return {"troupe-model-dbn", version}; }
model::CheckpointFormat denoiser_format(int version) { return {"troupe-model-motion", version}; }
bool is_npz(int version) { return version >= 2; }

template <class Archive>
dbn::TrainedDbn read_dbn(Archive& archive) {
  return dbn::TrainedDbn{dbn::load_dbn(archive), model::TrainingData::load(archive), model::read_int(archive, "run.step")};
}

template <class Archive>
tcdiff::TrainedMotion read_denoiser(Archive& archive) {
  return tcdiff::TrainedMotion{tcdiff::load_denoiser(archive), model::TrainingData::load(archive),
                               model::read_int(archive, "run.step")};
}

}  // namespace

std::string dbn_file_name(int version) { return is_npz(version) ? "dbn.npz" : "dbn.pt"; }
std::string denoiser_file_name(int version) { return is_npz(version) ? "denoiser.npz" : "motion.pt"; }

dbn::TrainedDbn load_dbn_file(const std::string& path, int version) {
  if (is_npz(version)) return model::load_npz_archive(path, dbn_format(version), read_dbn<model::NpzArchiveReader>);
  return model::load_checkpoint(path, dbn_format(version), read_dbn<torch::serialize::InputArchive>);
}

tcdiff::TrainedMotion load_denoiser_file(const std::string& path, int version) {
  if (is_npz(version)) return model::load_npz_archive(path, denoiser_format(version), read_denoiser<model::NpzArchiveReader>);
  return model::load_checkpoint(path, denoiser_format(version), read_denoiser<torch::serialize::InputArchive>);
}

void save_dbn_file(const std::string& path, const dbn::TrainedDbn& navigator) {
  model::save_npz_archive(path, dbn_format(kModelVersion), [&](model::NpzArchiveWriter& a) {
    dbn::save_dbn(a, navigator.model);
    navigator.data.save(a);
    model::write_int(a, "run.step", navigator.steps);
  });
}

void save_denoiser_file(const std::string& path, const tcdiff::TrainedMotion& denoiser) {
  model::save_npz_archive(path, denoiser_format(kModelVersion), [&](model::NpzArchiveWriter& a) {
    tcdiff::save_denoiser(a, denoiser.model);
    denoiser.data.save(a);
    model::write_int(a, "run.step", denoiser.steps);
  });
}

}  // namespace troupe::generate
