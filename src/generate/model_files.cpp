#include "generate/model_files.h"

#include "generate/model_description.h"
#include "model/common/checkpoint.h"
#include "model/common/npz_archive.h"
#include "model/common/training_data.h"

namespace troupe::generate {
namespace {

model::CheckpointFormat dbn_format(int version) { return {"troupe-model-dbn", version}; }
model::CheckpointFormat denoiser_format(int version) { return {"troupe-model-motion", version}; }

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

bool in_libtorch_archives(int version) { return version < 2; }

std::string dbn_file_name(int version) { return in_libtorch_archives(version) ? "dbn.pt" : "dbn.npz"; }
std::string denoiser_file_name(int version) { return in_libtorch_archives(version) ? "motion.pt" : "denoiser.npz"; }

dbn::TrainedDbn load_dbn_file(const std::string& path, int version) {
  if (in_libtorch_archives(version))
    return model::load_checkpoint(path, dbn_format(version), read_dbn<torch::serialize::InputArchive>);
  return model::load_npz_archive(path, dbn_format(version), read_dbn<model::NpzArchiveReader>);
}

tcdiff::TrainedMotion load_denoiser_file(const std::string& path, int version) {
  if (in_libtorch_archives(version))
    return model::load_checkpoint(path, denoiser_format(version), read_denoiser<torch::serialize::InputArchive>);
  return model::load_npz_archive(path, denoiser_format(version), read_denoiser<model::NpzArchiveReader>);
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
