#pragma once
// The network files of a model directory (generate/models.h), one per network:
//   version 2: dbn.npz and denoiser.npz, read by Troupe's own bounded .npz reader
//              (model/common/npz_archive.h);
//   version 1: dbn.pt and motion.pt, libtorch archives read through libtorch's loader, which
//              trusts its input.
// Kept apart from the rest of generation so that the readers build (and are fuzzed) alone.
#include <string>

#include "model/dbn/checkpoint.h"
#include "model/tcdiff/checkpoint.h"

namespace troupe::generate {

// Whether a folder of model format `version` keeps its networks in libtorch archives, which
// libtorch's loader reads trusting them (version 1).
bool in_libtorch_archives(int version);

// The file names in a folder of model format `version` (generate/model_description.h).
std::string dbn_file_name(int version);
std::string denoiser_file_name(int version);

// Throw Error "<path>: <problem>" for anything missing, malformed or of another format.
dbn::TrainedDbn load_dbn_file(const std::string& path, int version);
tcdiff::TrainedMotion load_denoiser_file(const std::string& path, int version);

// In the current version's format, atomically.
void save_dbn_file(const std::string& path, const dbn::TrainedDbn& navigator);
void save_denoiser_file(const std::string& path, const tcdiff::TrainedMotion& denoiser);

}  // namespace troupe::generate
